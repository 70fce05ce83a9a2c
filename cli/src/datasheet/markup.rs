//! The markup a datasheet inlines without escaping (the figures' SVG, the equations' MathML)
//! must be of the kind flatarm writes: one element, no script, no external reference, no event
//! handler.

/// Whether `markup` may be inlined unescaped: one `<root>` element without scripts, foreign
/// content, external references or event handlers.
pub(super) fn check(markup: &str, root: &str) -> Result<(), &'static str> {
    let s = markup.trim();
    let lower = s.to_ascii_lowercase();
    let open = format!("<{root}");
    if !lower.starts_with(&open) || !lower.ends_with(&format!("</{root}>")) {
        return Err(match root {
            "svg" => "it is not one <svg> element",
            _ => "it is not one <math> element",
        });
    }
    if lower.matches(&open).count() != 1 {
        return Err("it nests its root element");
    }
    if lower.contains("<script")
        || lower.contains("javascript:")
        || lower.contains("<foreignobject")
    {
        return Err("it contains a script or foreign content");
    }
    if lower.contains("href") || lower.contains("url(") || lower.contains("src=") {
        return Err("it refers to external resources");
    }
    if has_event_attr(&lower) {
        return Err("it has event handler attributes");
    }
    Ok(())
}

/// Whether an attribute like `onload=` appears in `markup` (lower-cased).
fn has_event_attr(markup: &str) -> bool {
    markup.match_indices(" on").any(|(i, _)| {
        let rest = &markup[i + 3..];
        let name_len = rest.chars().take_while(|c| c.is_ascii_alphabetic()).count();
        name_len > 0 && rest[name_len..].trim_start().starts_with('=')
    })
}
