use super::*;

/// The text of the element with `id`, up to its closing `</section>`.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .unwrap_or_else(|| panic!("no section {id}"));
    let end = html[start..].find("</section>").unwrap();
    &html[start..start + end]
}

fn body_rows(section: &str) -> usize {
    section
        .split("<tbody>")
        .skip(1)
        .map(|b| b[..b.find("</tbody>").unwrap()].matches("<tr").count())
        .sum()
}

fn svg(tag: &str) -> String {
    format!(
        "<svg width=\"10\" height=\"10\" viewBox=\"0 0 10 10\" xmlns=\"http://www.w3.org/2000/svg\">\n<text>{tag}</text>\n</svg>\n"
    )
}

const MATH_LHS: &str =
    "<math xmlns=\"http://www.w3.org/1998/Math/MathML\"><msub><mi>M</mi><mn>11</mn></msub></math>";
const MATH_RHS: &str = "<math xmlns=\"http://www.w3.org/1998/Math/MathML\" display=\"block\"><mrow><msub><mi>J</mi><mn>1</mn></msub><mo>+</mo><msub><mi>J</mi><mn>2</mn></msub></mrow></math>";

fn sample() -> Datasheet {
    Datasheet {
        name: "2-DOF prototype".into(),
        file: "robots/2dof.yaml".into(),
        description: "The planar prototype of Tonan et al., with a torsional spring at joint 2."
            .into(),
        plane: "horizontal plane".into(),
        links: vec![
            LinkRow {
                index: 1,
                mass: 0.0583,
                inertia: 1.52e-4,
                length: 0.15,
                com: 0.075,
                counterweight_mass: 0.0,
                counterweight_distance: 0.0,
            },
            LinkRow {
                index: 2,
                mass: 0.021,
                inertia: 3.1e-5,
                length: 0.1,
                com: 0.0123456,
                counterweight_mass: 0.0105,
                counterweight_distance: 0.03,
            },
        ],
        passive: vec![PassiveRow {
            joint: 2,
            stiffness: 0.0026,
            damping: 1.9e-5,
            ..Default::default()
        }],
        balance: vec![
            BalanceRow {
                link: 1,
                static_moment: 0.0123,
                offset_mm: 51.2,
                required: false,
                balanced: false,
            },
            BalanceRow {
                link: 2,
                static_moment: 2.0e-18,
                offset_mm: 0.0,
                required: true,
                balanced: true,
            },
        ],
        constants: vec![
            Constant {
                name: "I*_2".into(),
                value: 4.123456789e-5,
                unit: "kg m^2".into(),
                note: "tail inertia".into(),
            },
            Constant {
                name: "omega_n".into(),
                value: 8.796459,
                unit: "rad/s".into(),
                note: "natural frequency (eq. 19)".into(),
            },
        ],
        equations: vec![
            Equation {
                lhs: "M_11".into(),
                rhs: "J_1 + J_2 + 2 H_1_2 cos(q2)".into(),
                note: "mass matrix".into(),
                lhs_mathml: MATH_LHS.into(),
                rhs_mathml: MATH_RHS.into(),
            },
            Equation {
                lhs: "tau_1".into(),
                rhs: "M_11 ddq1 + M_12 ddq2 - H_1_2 sin(q2) (2 dq1 dq2 + dq2^2)".into(),
                ..Equation::default()
            },
        ],
        modes: vec![
            ModeRow {
                mode: "torque".into(),
                polynomial: "D_T".into(),
                index: 1,
                natural_hz: 0.5947,
                damping_ratio: 3.1e-3,
            },
            ModeRow {
                mode: "position".into(),
                polynomial: "D_P".into(),
                index: 1,
                natural_hz: 0.4123,
                damping_ratio: 2.2e-3,
            },
        ],
        sensitivity: vec![SensitivityRow {
            law: "exact (damped flat output), degree 11".into(),
            nominal_deg: Some(2.5e-7),
            k_minus_10_deg: Some(13.52),
            k_plus_10_deg: Some(12.9),
            c_extremes_deg: Some(3.3e-4),
            k_tolerance_pct: None,
        }],
        sensitivity_note: "Errors from -30 % to 30 %.".into(),
        motion: "Joint 1 from 0 to 90 deg in 1.5 s (rest to rest), then 1.5 s at rest.".into(),
        warnings: Vec::new(),
        recommended: Some(Recommended {
            requirement: "settles within 0.1 deg <b>".into(),
            rows: vec![(
                "robust R = 3".into(),
                vec!["17".into(), "1.0657 s".into(), "-".into()],
            )],
            verdict: "chosen: the robust R = 3 law".into(),
            race: vec![
                ("robust R = 3".into(), vec!["1.0657 s".into()]),
                ("ZVDD, bang-coast-bang".into(), vec!["1.1995 s".into()]),
            ],
        }),
        vibration: vec![
            VibrationRow {
                law: "9th-degree polynomial, c2 = 0".into(),
                tf_s: 1.5,
                slowed: false,
                passive_pp_deg: 21.53,
                passive_max_deg: 10.9,
                frequency_hz: Some(1.4),
                tip_error_mm: 3.2,
                tip_residual_mm: 18.77,
                settle_time_s: None,
                peak_torque: 0.0123,
                rms_torque: 0.00612,
            },
            VibrationRow {
                law: "11th-degree polynomial, c2 = 0".into(),
                tf_s: 1.5,
                slowed: false,
                passive_pp_deg: 19.1,
                passive_max_deg: 9.7,
                frequency_hz: Some(1.4),
                tip_error_mm: 2.9,
                tip_residual_mm: 16.4,
                settle_time_s: None,
                peak_torque: 0.0131,
                rms_torque: 0.0065,
            },
            VibrationRow {
                law: "11th-degree polynomial, c2 compensated".into(),
                tf_s: 1.9,
                slowed: true,
                passive_pp_deg: 0.0021,
                passive_max_deg: 0.0012,
                frequency_hz: None,
                tip_error_mm: 0.0004,
                tip_residual_mm: 1.7e-6,
                settle_time_s: Some(0.0),
                peak_torque: 0.0131,
                rms_torque: 0.0066,
            },
        ],
        plots: vec![
            Figure {
                title: "End-effector path".into(),
                caption: "x-y path of the tip.".into(),
                svg: svg("path-A"),
            },
            Figure {
                title: "Joint rotations".into(),
                caption: "q1 and q2 against time.".into(),
                svg: svg("joints-B"),
            },
            Figure {
                title: "Zoom".into(),
                caption: "The end of the motion.".into(),
                svg: svg("zoom-C"),
            },
        ],
    }
}

#[test]
fn every_section_row_and_plot_is_there() {
    let sheet = sample();
    let html = render(&sheet).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    for id in [
        "parameters",
        "balance",
        "constants",
        "modes",
        "equations",
        "motion",
        "vibration",
        "recommended",
        "sensitivity",
        "plots",
    ] {
        assert_eq!(
            html.matches(&format!("id=\"{id}\"")).count(),
            1,
            "section {id}"
        );
        assert!(
            html.contains(&format!("href=\"#{id}\"")),
            "nav link to {id}"
        );
    }
    for (i, f) in sheet.plots.iter().enumerate() {
        assert_eq!(
            html.matches(f.svg.trim()).count(),
            1,
            "figure {i} inlined once, unescaped"
        );
        assert!(html.contains(&format!("id=\"fig-{}\"", i + 1)));
        assert!(html.contains(&f.caption) && html.contains(&f.title));
    }
    assert_eq!(html.matches("<svg").count(), sheet.plots.len());

    let params = section(&html, "parameters");
    assert_eq!(body_rows(params), sheet.links.len() + sheet.passive.len());
    assert!(
        params.contains("0.0583") && params.contains("1.52×10⁻⁴") && params.contains("0.01235")
    );
    assert!(params.contains("0.0026") && params.contains("1.9×10⁻⁵"));

    let balance = section(&html, "balance");
    assert_eq!(body_rows(balance), sheet.balance.len());
    assert!(balance.contains("not required") && balance.contains("balanced (required)"));
    assert!(balance.contains("2×10⁻¹⁸") && balance.contains("51.2"));
    assert!(balance.contains("Every link that must be balanced is balanced"));

    let constants = section(&html, "constants");
    assert_eq!(body_rows(constants), 2);
    assert!(constants.contains("4.12346×10⁻⁵") && constants.contains("8.79646"));
    assert!(constants.contains("natural frequency (eq. 19)") && constants.contains("I*_2"));

    let equations = section(&html, "equations");
    assert_eq!(body_rows(equations), 2);
    assert!(
        equations.contains("J_1 + J_2 + 2 H_1_2 cos(q2)"),
        "the plain text as a title"
    );
    assert_eq!(
        equations.matches(MATH_LHS).count(),
        1,
        "MathML inlined, unescaped"
    );
    assert_eq!(equations.matches(MATH_RHS).count(), 1);
    assert!(
        equations.contains("<span class=\"eq\">M_11 ddq1"),
        "no MathML: plain text"
    );
    assert!(html.contains("id=\"eq-1\"") && html.contains("id=\"eq-2\""));

    let modes = section(&html, "modes");
    assert_eq!(body_rows(modes), 2);
    assert!(modes.contains("0.5947") && modes.contains("0.0031") && modes.contains("position"));

    let sens = section(&html, "sensitivity");
    assert_eq!(body_rows(sens), 1);
    assert!(sens.contains("2.5×10⁻⁷") && sens.contains("13.52") && sens.contains("—"));
    assert!(sens.contains("Errors from -30 % to 30 %."));

    assert!(section(&html, "motion").contains(&sheet.motion));

    let vibration = section(&html, "vibration");
    assert_eq!(
        body_rows(vibration),
        sheet.vibration.len(),
        "one row per law"
    );
    for v in &sheet.vibration {
        assert_eq!(vibration.matches(&format!("<td>{}</td>", v.law)).count(), 1);
    }
    assert!(
        vibration.contains("21.53") && vibration.contains("1.7×10⁻⁶") && vibration.contains("—")
    );

    // Self-contained: inline CSS, no scripts, no external resources.
    assert!(html.contains("<style>"));
    for bad in ["<script", "<link", "src=", "@import", "url(", "href=\"http"] {
        assert!(!html.contains(bad), "{bad}");
    }
}

#[test]
fn text_is_escaped_but_svg_is_not() {
    let mut sheet = sample();
    sheet.name = "<script>alert('x')</script> & co".into();
    sheet.description = "a <b>bold</b> claim".into();
    sheet.vibration[0].law = "law <i>".into();
    sheet.equations[0].rhs = "a < b && c > d".into();
    sheet.plots[0].caption = "<img src=x onerror=alert(1)>".into();
    let html = render(&sheet).unwrap();
    assert!(
        !html.to_ascii_lowercase().contains("<script"),
        "the name is escaped"
    );
    assert!(
        html.contains("&#60;script&#62;alert(&#39;x&#39;)&#60;/script&#62; &#38; co"),
        "{html}"
    );
    assert!(!html.contains("<b>bold</b>") && !html.contains("law <i>") && !html.contains("<img"));
    assert!(html.contains("a &#60; b &#38;&#38; c &#62; d"));
    assert!(
        html.contains("<text>path-A</text>"),
        "the SVG is inlined as markup"
    );
}

#[test]
fn unsafe_svg_is_refused() {
    for (bad, why) in [
        ("<p>not svg</p>", "not one"),
        ("<svg><script>alert(1)</script></svg>", "script"),
        ("<svg onload=\"alert(1)\"></svg>", "event"),
        ("<svg><image href=\"http://x/y.png\"/></svg>", "external"),
        ("<svg></svg><svg></svg>", "nests"),
    ] {
        let mut sheet = sample();
        sheet.plots[1].svg = bad.into();
        let e = render(&sheet).unwrap_err();
        assert!(
            matches!(e, DatasheetError::Svg { figure: 2, .. }),
            "{bad}: {e}"
        );
        assert!(e.to_string().contains(why), "{bad}: {e}");
    }
}

#[test]
fn unsafe_mathml_is_refused() {
    for (bad, why) in [
        ("<mrow><mi>x</mi></mrow>", "not one"),
        ("<math><mi>x</mi><script>alert(1)</script></math>", "script"),
        ("<math onclick=\"alert(1)\"><mi>x</mi></math>", "event"),
        ("<math><mi href=\"http://x\">x</mi></math>", "external"),
    ] {
        let mut sheet = sample();
        sheet.equations[1].rhs_mathml = bad.into();
        let e = render(&sheet).unwrap_err();
        assert!(
            matches!(e, DatasheetError::MathMl { equation: 2, .. }),
            "{bad}: {e}"
        );
        assert!(e.to_string().contains(why), "{bad}: {e}");
    }
}

#[test]
fn empty_sheet_renders_every_section() {
    let html = render(&Datasheet::default()).unwrap();
    for id in [
        "parameters",
        "balance",
        "constants",
        "modes",
        "equations",
        "motion",
        "vibration",
        "recommended",
        "sensitivity",
        "plots",
    ] {
        assert!(html.contains(&format!("<section id=\"{id}\">")), "{id}");
        assert_eq!(body_rows(section(&html, id)), 0);
    }
    assert!(html.contains("No plots.") && html.contains("No torque laws simulated."));
}

#[test]
fn unbalanced_design_is_flagged() {
    let mut sheet = sample();
    sheet.balance[1].balanced = false;
    let html = render(&sheet).unwrap();
    let balance = section(&html, "balance");
    assert!(
        balance.contains("NOT BALANCED (required)")
            && balance.contains("1 required link(s) not balanced")
    );
}

#[test]
fn warnings_follow_the_vibration_table_escaped() {
    let mut sheet = sample();
    let html = render(&sheet).unwrap();
    assert!(!html.contains("class=\"warning\""), "none without warnings");
    sheet.warnings = vec![
        "exact: amplified <errors>".into(),
        "robust R = 2: amplified".into(),
    ];
    let html = render(&sheet).unwrap();
    let vibration = section(&html, "vibration");
    assert_eq!(
        vibration.matches("<p class=\"warning\">").count(),
        2,
        "{vibration}"
    );
    assert!(
        vibration.contains("exact: amplified &#60;errors&#62;"),
        "{vibration}"
    );
}

/// The recommended motion's section shows every candidate's row, the verdict, escapes the text,
/// and says so when the file gives no tolerance; the vibration table says which law was slowed.
#[test]
fn the_recommended_motion_and_the_slowed_laws_are_shown() {
    let mut sheet = sample();
    let html = render(&sheet).unwrap();
    let rec = section(&html, "recommended");
    assert_eq!(
        body_rows(rec),
        3,
        "the decision's row and the race's two: {rec}"
    );
    assert!(rec.contains("<td>ZVDD, bang-coast-bang</td>") && rec.contains("1.1995 s"));
    assert!(
        rec.contains("<td>robust R = 3</td>") && rec.contains("1.0657 s"),
        "{rec}"
    );
    assert!(rec.contains("chosen: the robust R = 3 law"), "{rec}");
    assert!(rec.contains("0.1 deg &#60;b&#62;"), "{rec}");
    let vibration = section(&html, "vibration");
    assert_eq!(vibration.matches("yes, slowed").count(), 1, "{vibration}");
    assert!(vibration.contains(">1.9<"), "{vibration}");
    sheet.recommended = None;
    let html = render(&sheet).unwrap();
    assert!(section(&html, "recommended").contains("no <code>settle</code> tolerance"));
}
