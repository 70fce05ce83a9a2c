use super::geometry::clip_segment;
use super::*;

fn count(hay: &str, needle: &str) -> usize {
    hay.matches(needle).count()
}

/// The data lines of an SVG: polylines of the data stroke width.
fn data_lines(svg: &str) -> usize {
    svg.split("<polyline ")
        .skip(1)
        .filter(|t| {
            t[..t.find("/>").unwrap()].contains(&format!("stroke-width=\"{}\"", LINE_WIDTH * K))
        })
        .count()
}

fn texts(svg: &str) -> Vec<String> {
    svg.split("<text ")
        .skip(1)
        .map(|t| {
            t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()]
                .trim()
                .to_string()
        })
        .collect()
}

fn well_formed(svg: &str) {
    assert!(svg.starts_with("<svg "), "{}", &svg[..svg.len().min(80)]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_eq!(count(svg, "<text "), count(svg, "</text>"));
    assert!(
        !svg.contains("NaN") && !svg.contains("inf"),
        "non-finite coordinates in the SVG"
    );
}

fn sample() -> Plot {
    let t: Vec<f64> = (0..=500).map(|i| i as f64 * 0.01).collect();
    let q: Vec<f64> = t
        .iter()
        .map(|t| 10.0 * (-0.5 * t).exp() * (8.8 * t).sin())
        .collect();
    let q0: Vec<f64> = t
        .iter()
        .map(|t| 10.0 * (-2.0 * t).exp() * (8.8 * t).sin())
        .collect();
    let q1: Vec<f64> = t.iter().map(|t| 2.0 * (1.0 - (-t).exp())).collect();
    Plot::new("Joint 2 <passive> & friends", "t (s)", "q2 (deg)")
        .with_series(Series::new("c2 = 0 law", t.clone(), q))
        .with_series(Series::new("c2 != 0 law", t.clone(), q0))
        .with_series(Series::new("reference", t, q1))
}

#[test]
fn one_line_per_series_with_labels_and_legend() {
    let plot = sample();
    let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    well_formed(&svg);
    assert!(
        svg.starts_with("<svg width=\"800\" height=\"500\" viewBox=\"0 0 3200 2000\""),
        "{}",
        &svg[..90]
    );
    assert_eq!(data_lines(&svg), 3);
    for i in 0..3 {
        assert_eq!(count(&svg, &format!("class=\"line s{i}\"")), 1);
        assert_eq!(count(&svg, &format!("class=\"legend-swatch s{i}\"")), 1);
    }
    let texts = texts(&svg);
    for want in [
        "t (s)",
        "q2 (deg)",
        "c2 = 0 law",
        "c2 != 0 law",
        "reference",
        "Joint 2 &lt;passive&gt; &amp; friends",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no <text> {want:?} in {texts:?}"
        );
    }
    // Tick labels are plain, short numbers.
    assert!(texts.iter().any(|t| t == "0" || t == "0.0"), "{texts:?}");
    assert!(texts.iter().all(|t| t.len() < 40), "{texts:?}");
    // Distinct colours and dashes.
    let strokes: Vec<&str> = svg
        .split("class=\"line s")
        .skip(1)
        .map(|t| &t[t.find("stroke=\"").unwrap() + 8..][..7])
        .collect();
    assert_eq!(strokes.len(), 3);
    assert!(
        strokes[0] != strokes[1] && strokes[1] != strokes[2] && strokes[0] != strokes[2],
        "{strokes:?}"
    );
    assert_eq!(
        count(&svg, "stroke-dasharray"),
        2 * 2,
        "series 1 and 2 dashed, in lines and swatches"
    );
}

#[test]
fn styles_are_distinct_for_many_series() {
    let mut seen = std::collections::HashSet::new();
    for i in 0..32 {
        let (c, d) = style_of(i);
        assert!(
            seen.insert((c.0, c.1, c.2, d)),
            "series {i} repeats a style"
        );
    }
}

#[test]
fn nan_empty_single_and_constant_inputs_draw() {
    let plot = Plot::new("degenerate", "x (m)", "y (m)")
        .with_series(Series::new("empty", vec![], vec![]))
        .with_series(Series::new(
            "all nan",
            vec![f64::NAN, 1.0],
            vec![0.0, f64::INFINITY],
        ))
        .with_series(Series::new(
            "gappy",
            vec![0.0, 1.0, f64::NAN, 3.0],
            vec![1.0, 1.0, 5.0, 1.0],
        ))
        .with_series(Series::new("point", vec![2.0], vec![1.0]))
        .with_equal_aspect();
    let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    well_formed(&svg);
    assert_eq!(data_lines(&svg), 1, "only the gappy series has a line");
    assert_eq!(count(&svg, "<circle"), 1, "the single point is a dot");
    let texts = texts(&svg);
    assert!(texts.contains(&"empty (no data)".to_string()), "{texts:?}");
    assert!(
        texts.contains(&"all nan (no data)".to_string()),
        "{texts:?}"
    );
    assert!(texts.contains(&"gappy".to_string()) && texts.contains(&"point".to_string()));

    // No series at all, a single point, all-equal values.
    for plot in [
        Plot::new("", "x (m)", "y (m)"),
        Plot::new("one", "x (m)", "y (m)").with_series(Series::new("p", vec![0.0], vec![0.0])),
        Plot::new("flat", "t (s)", "q (deg)").with_series(Series::new(
            "c",
            vec![1.0; 10],
            vec![3.0; 10],
        )),
        Plot::new("huge", "t (s)", "q (deg)")
            .with_series(Series::new(
                "h",
                vec![-1e308, 1e308],
                vec![f64::MAX, -f64::MAX],
            ))
            .with_series(Series::new("b", vec![-1e300, 1e300], vec![1e300, -1e300])),
        Plot::new("tiny", "t (s)", "q (deg)").with_series(Series::new(
            "c",
            vec![0.0, 1e-300],
            vec![0.0, 1e-300],
        )),
    ] {
        let svg = to_svg(&plot, 400, 300).unwrap();
        well_formed(&svg);
        assert!(super::tests::texts(&svg).iter().any(|t| t == &plot.x_label));
    }
}

#[test]
fn bad_inputs_are_clear_errors() {
    let plot = Plot::new("bad", "x", "y").with_series(Series::new("s", vec![0.0, 1.0], vec![0.0]));
    let e = to_svg(&plot, 800, 500).unwrap_err();
    assert_eq!(
        e,
        PlotError::LengthMismatch {
            series: "s".into(),
            x: 2,
            y: 1
        }
    );
    assert!(e.to_string().contains("2 x values but 1 y values"));
    let plot = Plot::new("bad", "x", "y").with_ranges(Some((1.0, 1.0)), None);
    assert!(matches!(
        to_svg(&plot, 800, 500),
        Err(PlotError::InvalidRange { axis: 'x', .. })
    ));
    let plot = Plot::new("bad", "x", "y").with_ranges(None, Some((0.0, f64::NAN)));
    assert!(matches!(
        to_svg(&plot, 800, 500),
        Err(PlotError::InvalidRange { axis: 'y', .. })
    ));
    let plot = Plot::new("bad", "x", "y").with_ranges(Some((-1e308, 1e308)), None);
    assert!(matches!(
        to_svg(&plot, 800, 500),
        Err(PlotError::InvalidRange { axis: 'x', .. })
    ));
    assert!(matches!(
        to_svg(&sample(), 10, 10),
        Err(PlotError::Size { .. })
    ));
    let e = to_svg(&sample(), 800, u32::MAX).unwrap_err();
    assert!(
        e.to_string().contains("outside 240x160 to 10000x10000"),
        "{e}"
    );
}

#[test]
fn long_series_are_thinned_but_keep_their_peaks() {
    let n = 200_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
    let mut y: Vec<f64> = t.iter().map(|t| (40.0 * t).sin()).collect();
    y[123_457] = 5.0; // a one-sample spike must survive
    let plot = Plot::new("long", "t (s)", "y (-)").with_series(Series::new("s", t, y));
    let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    well_formed(&svg);
    assert_eq!(data_lines(&svg), 1);
    let line = svg.split("class=\"line s0\"").nth(1).unwrap();
    let points = line[line.find("points=\"").unwrap() + 8..]
        .split('"')
        .next()
        .unwrap();
    let pts: Vec<(i32, i32)> = points
        .split_whitespace()
        .map(|p| {
            let (a, b) = p.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    assert!(pts.len() <= MAX_POINTS + 2, "{} points", pts.len());
    let top = pts.iter().map(|p| p.1).min().unwrap();
    assert!(
        top < 100 * K as i32,
        "the spike is lost: highest point at y = {top} px"
    );
    assert!(svg.len() < 200_000, "{} bytes", svg.len());

    let pts = thin(
        &(0..10_000)
            .map(|i| (i as f64, (i % 7) as f64))
            .collect::<Vec<_>>(),
        400,
    );
    assert!(
        pts.len() <= 402 && pts.first() == Some(&(0.0, 0.0)) && pts.last() == Some(&(9999.0, 3.0))
    );
    assert!(pts.windows(2).all(|w| w[0].0 < w[1].0), "order kept");
}

#[test]
fn explicit_ranges_clip_and_zoom() {
    // A decaying oscillation about 1: zoom on its end in time, y fitted to what is visible.
    let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|t| 1.0 + 0.01 * (-0.3 * t).exp() * (6.0 * t).sin())
        .collect();
    let zoom = Plot::new("end", "t (s)", "x (m)")
        .with_series(Series::new("tip", t.clone(), y.clone()))
        .with_series(Series::new("gone", vec![0.0, 1.0], vec![0.0, 0.0]))
        .with_ranges(Some((8.0, 10.0)), None);
    let svg = to_svg(&zoom, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    well_formed(&svg);
    assert_eq!(data_lines(&svg), 1);
    let texts = texts(&svg);
    assert!(
        texts.contains(&"gone (outside range)".to_string()),
        "{texts:?}"
    );
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with("0.99") || t.starts_with("1.00")),
        "y fitted to the zoom: {texts:?}"
    );

    // A band in y cuts the oscillation into several pieces, each a polyline.
    let band = Plot::new("band", "t (s)", "x (m)")
        .with_series(Series::new("tip", t, y))
        .with_ranges(None, Some((1.002, 1.02)));
    let svg = to_svg(&band, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    well_formed(&svg);
    assert!(data_lines(&svg) > 3);
    assert_eq!(count(&svg, "class=\"line s0\""), data_lines(&svg));
}

#[test]
fn clipping_and_ranges_helpers() {
    let w = ((0.0, 1.0), (0.0, 1.0));
    assert_eq!(
        clip_segment((-1.0, 0.5), (2.0, 0.5), w),
        Some(((0.0, 0.5), (1.0, 0.5), true, true))
    );
    assert_eq!(
        clip_segment((0.2, 0.2), (0.8, 0.8), w),
        Some(((0.2, 0.2), (0.8, 0.8), false, false))
    );
    assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), w), None);
    let open = (
        (f64::NEG_INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::INFINITY),
    );
    assert_eq!(
        clip_polyline(&[(0.0, 0.0), (1e9, -1e9), (2.0, 3.0)], open).len(),
        1
    );
    let pieces = clip_polyline(&[(0.5, 0.5), (0.5, 2.0), (0.6, 0.5), (0.7, 0.6)], w);
    assert_eq!(pieces.len(), 2);
    assert_eq!(pieces[0], vec![(0.5, 0.5), (0.5, 1.0)]);
    assert!((pieces[1][0].0 - (0.5 + 0.1 / 1.5)).abs() < 1e-12 && pieces[1][0].1 == 1.0);
    assert_eq!(pieces[1][1..], [(0.6, 0.5), (0.7, 0.6)]);

    assert_eq!(padded(None), (0.0, 1.0));
    assert_eq!(padded(Some((0.0, 0.0))), (-1.0, 1.0));
    let (lo, hi) = padded(Some((2.0, 2.0)));
    assert!(lo < 2.0 && hi > 2.0);
    let (x, y) = equalize((0.0, 1.0), (0.0, 1.0), 200.0, 100.0);
    assert!(
        ((x.1 - x.0) / 200.0 - (y.1 - y.0) / 100.0).abs() < 1e-12
            && x == (-0.5, 1.5)
            && y == (0.0, 1.0)
    );
}

#[test]
fn equal_aspect_gives_equal_scales() {
    let th: Vec<f64> = (0..=360).map(|i| (i as f64).to_radians()).collect();
    let plot = Plot::new("circle", "x (m)", "y (m)")
        .with_series(Series::new(
            "tip",
            th.iter().map(|t| 0.3 * t.cos()).collect(),
            th.iter().map(|t| 0.3 * t.sin()).collect(),
        ))
        .with_equal_aspect();
    let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    let line = svg.split("class=\"line s0\"").nth(1).unwrap();
    let points = line[line.find("points=\"").unwrap() + 8..]
        .split('"')
        .next()
        .unwrap();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for p in points.split_whitespace() {
        let (a, b) = p.split_once(',').unwrap();
        xs.push(a.parse::<i32>().unwrap());
        ys.push(b.parse::<i32>().unwrap());
    }
    let wx = xs.iter().max().unwrap() - xs.iter().min().unwrap();
    let wy = ys.iter().max().unwrap() - ys.iter().min().unwrap();
    assert!(
        (wx - wy).abs() <= 2 * K as i32,
        "a circle drawn {wx} x {wy} px"
    );
}

#[test]
fn legend_avoids_the_data() {
    // y = x^4 fills the lower left and the upper right: the legend goes to the upper left.
    let x: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
    let plot = Plot::new("", "x (m)", "y (m)").with_series(Series::new(
        "quartic",
        x.clone(),
        x.iter().map(|x| x.powi(4)).collect(),
    ));
    let svg = to_svg(&plot, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    let legend = svg
        .split("<rect ")
        .find(|r| r.contains("opacity=\"0.9\""))
        .expect("a legend box");
    let x0: i32 = legend[legend.find("x=\"").unwrap() + 3..]
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let y0: i32 = legend[legend.find("y=\"").unwrap() + 3..]
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        x0 < (DEFAULT_WIDTH * K) as i32 / 2 && y0 < (DEFAULT_HEIGHT * K) as i32 / 2,
        "legend at {x0}, {y0}"
    );
}

#[test]
fn simplify_keeps_ends_and_spikes() {
    let pts: Vec<Pt> = (0..1000)
        .map(|i| (i as f64 * 0.001, if i == 500 { 1.0 } else { 0.0 }))
        .collect();
    let out = simplify(&pts, (100.0, 100.0), 2.0);
    assert_eq!((out.first(), out.last()), (pts.first(), pts.last()));
    assert!(out.contains(&(0.5, 1.0)), "the spike survives");
    assert!(out.len() < 60, "{} points", out.len());
    assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
    assert_eq!(simplify(&[(1.0, 1.0)], (1.0, 1.0), 2.0), vec![(1.0, 1.0)]);
    assert!(simplify(&[], (1.0, 1.0), 2.0).is_empty());
}

#[test]
fn random_inputs_never_panic() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for case in 0..150 {
        let mut plot = Plot::new(format!("case {case}"), "x (m)", "y (m)");
        plot.equal_aspect = next() < 0.3;
        let scale = 10f64.powi((next() * 40.0 - 20.0) as i32);
        let offset = (next() - 0.5) * 10.0 * scale * 10f64.powi((next() * 6.0) as i32);
        for s in 0..(next() * 5.0) as usize {
            let n = [0, 1, 2, 3, 50, 5000][(next() * 6.0) as usize];
            let pick = |u: f64, v: f64| match (u * 40.0) as u32 {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => offset,
                _ => offset + (v - 0.5) * scale,
            };
            let x: Vec<f64> = (0..n).map(|_| pick(next(), next())).collect();
            let y: Vec<f64> = (0..n).map(|_| pick(next(), next())).collect();
            plot.series.push(Series::new(format!("s{s}"), x, y));
        }
        if next() < 0.3 {
            let (a, b) = (offset + (next() - 0.5) * scale, next() * scale);
            plot.x_range = Some((a, a + b.max(scale * 1e-3)));
        }
        if next() < 0.3 {
            let (a, b) = (offset + (next() - 0.5) * scale, next() * scale);
            plot.y_range = Some((a, a + b.max(scale * 1e-3)));
        }
        let (w, h) = (
            240 + (next() * 1500.0) as u32,
            160 + (next() * 1000.0) as u32,
        );
        match to_svg(&plot, w, h) {
            Ok(svg) => well_formed(&svg),
            Err(e) => assert!(
                matches!(e, PlotError::InvalidRange { .. }),
                "case {case}: {e}"
            ),
        }
    }
}

#[test]
fn tick_format_is_short() {
    let f = TickFormat::new(&[0.0, 0.25, 0.5, 0.75]);
    assert_eq!(
        (f.format(0.25), f.format(-1e-17), f.format(0.5)),
        ("0.25".into(), "0.00".into(), "0.50".into())
    );
    let f = TickFormat::new(&[0.1, 0.2, 0.30000000000000004]);
    assert_eq!(f.format(0.30000000000000004), "0.3");
    let f = TickFormat::new(&[0.0, 1e-4, 2e-4]);
    assert_eq!(f.format(2e-4), "2e-4");
    let f = TickFormat::new(&[0.49995, 0.5, 0.50005]);
    assert_eq!(f.format(0.49995), "0.49995");
}

fn heat_sample() -> HeatMap {
    HeatMap {
        title: "residual".into(),
        x_label: "k error (%)".into(),
        y_label: "c error (%)".into(),
        value_label: "residual (deg)".into(),
        x: vec![-10.0, 0.0, 10.0],
        y: vec![-50.0, 50.0],
        values: vec![1.0, 1e-3, 10.0, 2.0, f64::NAN, 100.0],
        log: true,
    }
}

/// The fill colour of each `<rect>` with `class`.
fn fills(svg: &str, class: &str) -> Vec<String> {
    svg.split(&format!("<rect class=\"{class}\""))
        .skip(1)
        .map(|r| {
            let f = &r[r.find("fill=\"").unwrap() + 6..];
            f[..f.find('"').unwrap()].to_string()
        })
        .collect()
}

#[test]
fn heat_map_colours_each_cell_by_its_value() {
    let map = heat_sample();
    let svg = heatmap_svg(&map, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    well_formed(&svg);
    let cells = fills(&svg, "cell");
    assert_eq!(cells.len(), 6);
    assert_eq!(fills(&svg, "scale").len(), 64);
    // Log scale over 1e-3 ..= 100: the smallest value is the darkest, the largest the lightest,
    // 1 sits at 3/5 of the way; the missing one is grey.
    assert_eq!(cells[1].to_ascii_uppercase(), "#440154");
    assert_eq!(cells[5].to_ascii_uppercase(), "#FDE725");
    assert_eq!(cells[4].to_ascii_uppercase(), "#DDDDDD");
    let want = ramp_hex(0.6);
    assert_eq!(cells[0].to_ascii_uppercase(), want);
    let texts = texts(&svg);
    for want in [
        "k error (%)",
        "c error (%)",
        "residual (deg)",
        "—",
        "0.001",
        "100",
        "2",
    ] {
        assert!(texts.iter().any(|t| t == want), "{want} in {texts:?}");
    }
    // Linear: 10 is (10 - 0.001)/(100 - 0.001) of the way.
    let lin = HeatMap {
        log: false,
        ..heat_sample()
    };
    let svg = heatmap_svg(&lin, DEFAULT_WIDTH, DEFAULT_HEIGHT).unwrap();
    assert_eq!(
        fills(&svg, "cell")[2].to_ascii_uppercase(),
        ramp_hex((10.0 - 1e-3) / (100.0 - 1e-3))
    );
}

/// The colour a fraction of the way along the ramp, from its anchors (linear interpolation by
/// hand).
fn ramp_hex(f: f64) -> String {
    let anchors = [
        (0x44, 0x01, 0x54),
        (0x41, 0x44, 0x87),
        (0x2a, 0x78, 0x8e),
        (0x22, 0xa8, 0x84),
        (0x7a, 0xd1, 0x51),
        (0xfd, 0xe7, 0x25),
    ];
    let pos = f * 5.0;
    let i = (pos.floor() as usize).min(4);
    let t = pos - i as f64;
    let (a, b) = (anchors[i], anchors[i + 1]);
    let m = |x: i32, y: i32| (x as f64 + t * (y - x) as f64).round() as i32;
    format!("#{:02X}{:02X}{:02X}", m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

#[test]
fn heat_map_errors_are_clear() {
    let mut map = heat_sample();
    map.values.pop();
    let e = heatmap_svg(&map, 800, 500).unwrap_err();
    assert_eq!(e.to_string(), "a heat map of 3 x 2 cells has 5 values");
    let mut map = heat_sample();
    map.x = vec![0.0, 0.0, 1.0];
    assert!(matches!(
        heatmap_svg(&map, 800, 500),
        Err(PlotError::InvalidRange { axis: 'x', .. })
    ));
    let mut map = heat_sample();
    map.y.clear();
    map.values.clear();
    assert!(matches!(
        heatmap_svg(&map, 800, 500),
        Err(PlotError::InvalidRange { axis: 'y', .. })
    ));
    // All values missing, or all equal: still a map.
    for values in [vec![f64::NAN; 6], vec![3.0; 6]] {
        let map = HeatMap {
            values,
            ..heat_sample()
        };
        well_formed(&heatmap_svg(&map, 400, 300).unwrap());
    }
}
