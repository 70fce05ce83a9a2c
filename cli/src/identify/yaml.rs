//! `flatarm identify --write`: the identified `stiffness` and `damping` written into the robot
//! file's text in place, so that its comments and layout stay; the edited text is parsed back and
//! must give exactly the new values.

use super::IdentifyError;

/// The text before a `#` comment on a line (outside quotes; robot files quote nothing that holds
/// `#` in the passive joints).
fn code(line: &str) -> &str {
    line.split('#').next().unwrap_or(line)
}

/// The byte range of the number after `key:` in `text[range]`, outside comments.
fn value_after(text: &str, range: (usize, usize), key: &str) -> Option<(usize, usize)> {
    let mut offset = range.0;
    for line in text[range.0..range.1].split_inclusive('\n') {
        let c = code(line);
        let mut from = 0;
        while let Some(i) = c[from..].find(key) {
            let at = from + i;
            let before = c[..at].chars().next_back();
            // A whole key: `joint:` must not match the end of `passive_joint:`.
            if before.is_none_or(|ch| !(ch.is_alphanumeric() || ch == '_')) {
                let rest = &c[at + key.len()..];
                let lead = rest.len() - rest.trim_start().len();
                let len = rest
                    .trim_start()
                    .find(|ch: char| !(ch.is_ascii_digit() || "+-.eE".contains(ch)))
                    .unwrap_or(rest.trim_start().len());
                if len > 0 {
                    let start = offset + at + key.len() + lead;
                    return Some((start, start + len));
                }
            }
            from = at + key.len();
        }
        offset += line.len();
    }
    None
}

/// The byte ranges of the entries of the block list under the top-level `passive_joints:`.
fn entries(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut offset = 0;
    let mut inside = false;
    let mut list_indent = None;
    for line in text.split_inclusive('\n') {
        let c = code(line);
        let indent = c.len() - c.trim_start().len();
        let blank = c.trim().is_empty();
        if !inside {
            inside = c.trim_end() == "passive_joints:" && indent == 0;
        } else if !blank {
            if indent == 0 && !c.trim_start().starts_with('-') {
                break;
            }
            if c.trim_start().starts_with('-') && list_indent.is_none_or(|li| li == indent) {
                list_indent = Some(indent);
                if let Some(last) = out.last_mut() {
                    let (_, end): &mut (usize, usize) = last;
                    *end = offset;
                }
                out.push((offset, text.len()));
            }
        }
        offset += line.len();
        if !inside {
            continue;
        }
        if let Some(last) = out.last_mut() {
            last.1 = offset;
        }
    }
    out
}

/// `text` with passive joint `joint`'s `stiffness` and `damping` set to `k` and `c` (the other
/// text untouched), checked by parsing it back as a robot (`file` names it in messages).
///
/// # Errors
/// [`IdentifyError::Joint`] if the joint's entry, or its keys, cannot be found in a block-style
/// `passive_joints` list, or the edited text does not give the new values back.
pub fn set_passive_joint(
    text: &str,
    file: &str,
    joint: usize,
    k: f64,
    c: f64,
) -> Result<String, IdentifyError> {
    let missing = |what: String| {
        IdentifyError::Joint(format!(
            "{file}: cannot find {what} to edit (a block list under `passive_joints:` is \
             needed); edit the file by hand with the values printed"
        ))
    };
    let entry = entries(text)
        .into_iter()
        .find(|&r| {
            value_after(text, r, "joint:").and_then(|(a, b)| text[a..b].parse::<usize>().ok())
                == Some(joint)
        })
        .ok_or_else(|| missing(format!("the entry of joint {joint}")))?;
    let ks =
        value_after(text, entry, "stiffness:").ok_or_else(|| missing("`stiffness:`".into()))?;
    let cs = value_after(text, entry, "damping:").ok_or_else(|| missing("`damping:`".into()))?;
    let (k_text, c_text) = (format!("{k:.4e}"), format!("{c:.4e}"));
    let mut edits = [(ks, k_text.as_str()), (cs, c_text.as_str())];
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.0));
    let mut out = text.to_string();
    for ((a, b), v) in edits {
        out.replace_range(a..b, v);
    }
    let robot = flatarm_codegen::model::parse(&out, file)
        .map_err(|e| IdentifyError::Joint(format!("the edited file does not parse: {e}")))?;
    let back = robot
        .passive
        .get(joint.wrapping_sub(robot.motors() + 1))
        .copied()
        .ok_or_else(|| missing(format!("passive joint {joint}")))?;
    let want = (k_text.parse::<f64>(), c_text.parse::<f64>());
    if (Ok(back.stiffness), Ok(back.damping)) != want {
        return Err(IdentifyError::Joint(format!(
            "{file}: the edit did not give back the new values; edit the file by hand"
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_keep_comments_and_layout() {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/2dof.yaml"))
                .unwrap();
        let out = set_passive_joint(&text, "robots/2dof.yaml", 2, 2.7e-3, 2.0e-5).unwrap();
        assert!(
            out.contains("    stiffness: 2.7000e-3  # N m/rad (Table II)"),
            "{out}"
        );
        assert!(
            out.contains("    damping: 2.0000e-5   # N m s/rad (Table II)"),
            "{out}"
        );
        // Nothing else changed.
        let diff: Vec<_> = text
            .lines()
            .zip(out.lines())
            .filter(|(a, b)| a != b)
            .collect();
        assert_eq!(diff.len(), 2, "{diff:?}");
        // Flow style, several passive joints.
        let text = "name: t\nplane: horizontal\nlinks:\n  - { mass: 0.03, inertia: 4.0e-5, length: 0.12, com: 0.06 }\n  - { mass: 0.02, inertia: 3.0e-5, length: 0.10, com: 0.05, counterweight: { mass: 0.2, distance: 0.01 } }\n  - { mass: 0.01, inertia: 2.0e-5, length: 0.08, com: 0.0 }\npassive_joints:\n  - { joint: 2, stiffness: 5.0e-3, damping: 2.0e-5 }  # joint: 3 is next\n  - { joint: 3, stiffness: 2.0e-3, damping: 1.0e-5 }\n";
        let out = set_passive_joint(text, "t.yaml", 3, 1.0e-3, 3.0e-6).unwrap();
        assert!(
            out.contains("{ joint: 2, stiffness: 5.0e-3, damping: 2.0e-5 }  # joint: 3 is next")
        );
        assert!(
            out.contains("{ joint: 3, stiffness: 1.0000e-3, damping: 3.0000e-6 }"),
            "{out}"
        );
        let e = set_passive_joint(text, "t.yaml", 1, 1.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("the entry of joint 1"), "{e}");
    }
}
