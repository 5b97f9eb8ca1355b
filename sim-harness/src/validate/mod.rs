//! `budge-sim validate`: the simulator checks, push by push, what the planner promises about
//! each push it returns ([`promise`]), on heaps sampled as the study samples them ([`run`]),
//! and reports rates per policy and promise with the worst cases drawn ([`report`]).

pub mod promise;
pub mod report;
pub mod run;

pub use promise::{classify, Promise, Verdict, Verdicts};
pub use report::{analyse, ValidateReport};
pub use run::{
    check_heap, check_push, check_pushes, HeapChecks, PushCheck, ValidateConfig, ValidateSettings,
};
