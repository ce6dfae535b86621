//! JSON output in the layout of the repository's robot files: pretty-printed with
//! two-space indentation, but arrays of numbers kept on one line (`[0.3, 0.0, 0.1]`).

use anyhow::Result;
use serde::Serialize;

/// Serialise `value` like `serde_json::to_string_pretty`, then put every array that holds
/// only numbers on one line, and end with a newline.
pub(crate) fn to_string_compact_arrays<T: Serialize>(value: &T) -> Result<String> {
    let pretty = serde_json::to_string_pretty(value)?;
    let mut out = collapse_number_arrays(&pretty);
    out.push('\n');
    Ok(out)
}

/// Collapse each `[ ... ]` whose contents are only numbers, commas and whitespace.
fn collapse_number_arrays(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('[') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        let close = after.find(']');
        let inner = close.map(|c| &after[..c]);
        match inner {
            Some(inner)
                if !inner.trim().is_empty()
                    && inner.chars().all(|ch| {
                        ch.is_ascii_digit() || ",.-+eE".contains(ch) || ch.is_whitespace()
                    }) =>
            {
                let items: Vec<&str> = inner.split(',').map(str::trim).collect();
                out.push('[');
                out.push_str(&items.join(", "));
                out.push(']');
                rest = &after[inner.len() + 1..];
            }
            _ => {
                out.push('[');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_robot_file_round_trips_byte_for_byte() {
        let path = crate::paths::workspace_root().join("data/robots/chapter-as-printed.json");
        let text = std::fs::read_to_string(path).unwrap();
        let spec: dynamics::RobotSpec = serde_json::from_str(&text).unwrap();
        assert_eq!(to_string_compact_arrays(&spec).unwrap(), text);
    }

    #[test]
    fn only_number_arrays_are_collapsed() {
        let v =
            serde_json::json!({"a": [1.0, -2.5e-3], "b": [[1, 2], [3]], "c": ["x", "y"], "d": []});
        let s = to_string_compact_arrays(&v).unwrap();
        assert!(s.contains("\"a\": [1.0, -0.0025]"), "{s}");
        assert!(s.contains("[1, 2],\n"), "{s}");
        assert!(s.contains("\"x\",\n"), "{s}");
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back, v);
    }
}
