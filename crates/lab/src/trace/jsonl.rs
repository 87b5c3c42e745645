//! Traces as JSON Lines.

use std::io::{BufRead, Write};

use super::record::{MAX_TRACE_LINE, MAX_TRACE_RECORDS, Record};
use frta_sim::SimError;

/// Writes `records` as JSON Lines.
///
/// # Errors
/// [`SimError::Io`] if writing fails.
pub fn write_jsonl(records: &[Record], out: &mut dyn Write) -> Result<(), SimError> {
    let io = |e: std::io::Error| SimError::Io {
        path: "trace".into(),
        reason: e.to_string(),
    };
    for r in records {
        serde_json::to_writer(&mut *out, r).map_err(|e| io(e.into()))?;
        out.write_all(b"\n").map_err(io)?;
    }
    out.flush().map_err(io)
}

/// Reads a JSON Lines trace, refusing lines over [`MAX_TRACE_LINE`] bytes and traces over
/// [`MAX_TRACE_RECORDS`] records.
///
/// # Errors
/// [`SimError::Json`] naming the line for a bad record, [`SimError::Io`] for a read error or
/// a trace over the limits.
pub fn read_jsonl(input: &mut dyn BufRead, name: &str) -> Result<Vec<Record>, SimError> {
    let mut records = Vec::new();
    let mut line = Vec::new();
    for n in 1.. {
        line.clear();
        let got = std::io::Read::take(&mut *input, MAX_TRACE_LINE as u64 + 1)
            .read_until(b'\n', &mut line)
            .map_err(|e| SimError::Io {
                path: name.into(),
                reason: e.to_string(),
            })?;
        if got == 0 {
            break;
        }
        if line.len() > MAX_TRACE_LINE || records.len() >= MAX_TRACE_RECORDS {
            return Err(SimError::Io {
                path: name.into(),
                reason: format!(
                    "line {n}: over the limits (frta_lab::trace::MAX_TRACE_LINE bytes a line, MAX_TRACE_RECORDS lines)"
                ),
            });
        }
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let r: Record = serde_json::from_slice(&line).map_err(|e| SimError::Json {
            name: name.into(),
            line: n,
            column: e.column(),
            reason: e.to_string(),
        })?;
        records.push(r);
    }
    Ok(records)
}
