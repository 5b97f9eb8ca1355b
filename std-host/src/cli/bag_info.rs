//! `budge bag-info`: the topics of a ROS 2 bag.

use std::io::Write;

use super::{write_json, BagInfoArgs, CliError};
use crate::io::bag::Bag;

/// A log time as `--stamp` reads it: seconds, a point and nine digits.
fn stamp(ns: u64) -> String {
    format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000)
}

pub(super) fn run_bag_info(args: &BagInfoArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let bag = Bag::open(&args.bag)?;
    let topics = bag.info()?;
    if args.json {
        return write_json(out, &topics);
    }
    writeln!(
        out,
        "{}: {} files, {} topics",
        args.bag.display(),
        bag.files.len(),
        topics.len()
    )?;
    for t in &topics {
        #[allow(clippy::cast_precision_loss)]
        let span = (t.last_time_ns - t.first_time_ns) as f64 * 1e-9;
        writeln!(
            out,
            "  {} ({}, {}): {} messages over {span:.3} s, logged {} to {}",
            t.topic,
            t.schema,
            t.message_encoding,
            t.count,
            stamp(t.first_time_ns),
            stamp(t.last_time_ns)
        )?;
        if let Some(first) = &t.first {
            writeln!(out, "    first: {first}")?;
        }
    }
    Ok(())
}
