//! The worst cases' pictures: each broken push executed again from its saved heap and drawn
//! before and after, with the breaking contact marked.

use std::path::{Path, PathBuf};

use super::{ValidateReport, WorstCase};
use crate::episode::PushFile;
use crate::error::SimError;
use crate::heap::build_shapes;
use crate::objects::Library;
use crate::picture::{render_pair_marked, Arrow, ContactMark};
use crate::push::{execute_push, PushParams, Segment};
use crate::state::HeapState;

/// File name of a worst case's picture inside `worst/`.
pub fn worst_picture_name(w: &WorstCase) -> String {
    format!("{}-heap-{}-{}.png", w.promise, w.seed, w.policy)
}

/// Renders each worst case of `report` into `out/worst/`, before and after with the contact
/// marked, from the broken cases' files in the `broken/` folder of one of `dirs` (the push is
/// executed again from the saved heap: same state, same bits). Returns the pictures written.
pub fn render_worst(
    report: &ValidateReport,
    dirs: &[PathBuf],
    assets: Option<&Path>,
    out: &Path,
) -> Result<Vec<PathBuf>, SimError> {
    let target = out.join("worst");
    let mut written = Vec::new();
    for w in &report.worst {
        let find = |name: &str| {
            dirs.iter()
                .map(|d| d.join("broken").join(name))
                .find(|p| p.exists())
                .ok_or_else(|| {
                    SimError::InvalidParameter(format!(
                        "broken/{name} is in none of the run folders"
                    ))
                })
        };
        let heap = find(&format!("heap-{}.heap.json", w.seed))?;
        let push = find(&format!("heap-{}.{}.push.json", w.seed, w.policy))?;
        let state = HeapState::load(&heap)?;
        let push = PushFile::load(&push)?;
        let lib = Library::for_state(assets, &state)?;
        let shapes = build_shapes(&lib, &state)?;
        let seg = Segment {
            start: push.start,
            end: push.end,
        };
        let after = execute_push(
            &state,
            &shapes,
            seg,
            &budge::Pusher::default(),
            &PushParams::default(),
        )?;
        std::fs::create_dir_all(&target).map_err(crate::error::io_err(&target))?;
        let path = target.join(worst_picture_name(w));
        let mark = ContactMark {
            at: w.at,
            caption: format!("{} {}: {}", w.policy, w.promise, w.detail),
        };
        let arrow = Arrow {
            start: push.start,
            end: push.end,
        };
        render_pair_marked(&lib, &state, Some(arrow), &after.state, &mark, &path)?;
        written.push(path);
    }
    Ok(written)
}
