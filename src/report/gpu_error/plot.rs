//! The Pareto fronts of `report gpu-error` and their chart (plotters; SVG,
//! and PNG through plotters' bitmap backend with the DejaVu Sans font
//! embedded, so that no system font is needed).

use super::{Family, ResultRow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One method in a panel: median GPU time over the panel's scenes, worst
/// `rel_rms` over them.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PanelPoint {
    pub method: String,
    pub family: String,
    pub gpu_ms: f64,
    pub ratio_to_point: f64,
    pub rel_rms: f64,
    pub on_front: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct Panel {
    /// The gpu-error panel's scene family (`None`: the picture panel's).
    pub family: Option<Family>,
    pub title: String,
    pub scenes: usize,
    pub points: Vec<PanelPoint>,
    /// The front, by increasing GPU time (strictly decreasing error).
    pub front: Vec<String>,
    /// The axes' titles.
    pub x_desc: String,
    pub y_desc: String,
}

impl Panel {
    /// The fastest method whose worst error is at most `level`.
    pub fn fastest_within(&self, level: f64) -> Option<&PanelPoint> {
        self.points
            .iter()
            .filter(|p| p.rel_rms <= level)
            .min_by(|a, b| a.gpu_ms.total_cmp(&b.gpu_ms))
    }
}

/// Sorts `points` by time (ties by error) and marks the Pareto front: each
/// point more accurate than every faster one. The front's methods, by
/// increasing time.
pub fn mark_front(points: &mut [PanelPoint]) -> Vec<String> {
    points.sort_by(|a, b| {
        a.gpu_ms
            .total_cmp(&b.gpu_ms)
            .then(a.rel_rms.total_cmp(&b.rel_rms))
    });
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for p in points.iter_mut() {
        if p.rel_rms < best {
            best = p.rel_rms;
            p.on_front = true;
            front.push(p.method.clone());
        }
    }
    front
}

fn median(v: Vec<f64>) -> f64 {
    crate::report::spread(v).0
}

/// The panels of the results that have rows, each with its front marked.
pub fn panels(results: &[ResultRow]) -> Vec<Panel> {
    let mut out = Vec::new();
    for family in Family::ALL {
        let rows: Vec<&ResultRow> = results
            .iter()
            .filter(|r| r.scene_family == family)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let mut scenes: Vec<&str> = rows.iter().map(|r| r.scene.as_str()).collect();
        scenes.sort();
        scenes.dedup();
        let mut methods: Vec<&str> = rows.iter().map(|r| r.method.as_str()).collect();
        methods.sort();
        methods.dedup();
        // A method some scene refused (a budget its map does not reach) has
        // no worst over the panel: it stays in the per-scene tables only.
        let mut points: Vec<PanelPoint> = methods
            .iter()
            .filter_map(|m| {
                let of: Vec<&&ResultRow> = rows.iter().filter(|r| r.method == *m).collect();
                let mut seen: Vec<&str> = of.iter().map(|r| r.scene.as_str()).collect();
                seen.sort();
                seen.dedup();
                (seen.len() == scenes.len()).then_some(of)
            })
            .map(|of| PanelPoint {
                method: of[0].method.clone(),
                family: of[0].method_family.clone(),
                gpu_ms: median(of.iter().map(|r| r.gpu_ms).collect()),
                ratio_to_point: median(of.iter().map(|r| r.ratio_to_point).collect()),
                rel_rms: of.iter().map(|r| r.error.rel_rms).fold(0.0, f64::max),
                on_front: false,
            })
            .collect();
        let front = mark_front(&mut points);
        out.push(Panel {
            family: Some(family),
            title: family.title().to_string(),
            scenes: scenes.len(),
            points,
            front,
            x_desc: "lighting pass, GPU ms (median over scenes)".into(),
            y_desc: "worst rel_rms over scenes".into(),
        });
    }
    out
}

/// A colour per method family, fixed by its place in the registry; a
/// group that is no registry family (the picture panel's sample counts)
/// takes its place `k` in the panel's legend.
fn colour(family: &str, k: usize) -> RGBColor {
    const PALETTE: [RGBColor; 12] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
        RGBColor(0, 0, 128),
        RGBColor(128, 0, 0),
    ];
    // Area, environment and glossy families never share a panel: each
    // table's GPU methods take the palette from its start, after `none`
    // (the first GPU entry of each, `methods` tests).
    let gpu_names = |t: &'static [crate::methods::Entry]| {
        t.iter()
            .filter(|e| e.gpu.is_some())
            .skip(1)
            .map(|e| e.name)
            .collect::<Vec<_>>()
    };
    let area = gpu_names(crate::methods::AREA_METHODS);
    let env = gpu_names(crate::methods::ENV_METHODS);
    let glossy = gpu_names(crate::methods::ENV_PHONG_METHODS);
    // The shadow modes from the first: `off` is a row of the panel.
    let shadow: Vec<&str> = crate::methods::SHADOW_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
        .map(|e| e.name)
        .collect();
    let k = [area, env, glossy, shadow]
        .iter()
        .find_map(|t| t.iter().position(|n| *n == family))
        .unwrap_or(k);
    PALETTE[k % PALETTE.len()]
}

/// A tick label with about two significant digits (`0.25`, `3.1`, `120`).
fn short(v: f64) -> String {
    match v.abs() {
        a if a >= 10.0 => format!("{v:.0}"),
        a if a >= 1.0 => format!("{v:.1}"),
        a if a >= 0.1 => format!("{v:.2}"),
        _ => format!("{v:.1e}"),
    }
}

const PANEL: (u32, u32) = (900, 560);
/// Width of the legend beside each panel's chart.
const LEGEND_WIDTH: u32 = 210;
/// Errors drawn at most this high.
const CLIP: f64 = 1e2;
const COLUMNS: u32 = 2;

fn chart_size(n: usize) -> (u32, u32) {
    let rows = (n as u32).div_ceil(COLUMNS).max(1);
    (PANEL.0 * COLUMNS, PANEL.1 * rows)
}

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (once).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid; a failure would only lose the labels.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let rows = (panels.len() as u32).div_ceil(COLUMNS).max(1) as usize;
    let areas = root.split_evenly((rows, COLUMNS as usize));
    for (p, area) in panels.iter().zip(areas) {
        let (plot_area, legend_area) = area.split_horizontally(PANEL.0 - LEGEND_WIDTH);
        // Errors above CLIP (the paper's Phong models reach 1e35) are drawn
        // at CLIP as triangles, so that the rest keeps its scale.
        let at = |q: &PanelPoint| (q.gpu_ms.max(1e-3), q.rel_rms.clamp(1e-9, CLIP));
        let (x0, x1) = p.points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), q| {
            (a.min(at(q).0), b.max(at(q).0))
        });
        let (y0, y1) = p.points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), q| {
            (a.min(at(q).1), b.max(at(q).1))
        });
        let clipped = p.points.iter().any(|q| q.rel_rms > CLIP);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(
                format!(
                    "{} ({} scene(s)){}",
                    p.title,
                    p.scenes,
                    if clipped { ", errors > 1e2 at 1e2" } else { "" }
                ),
                ("sans-serif", 19),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(
                (x0 / 1.3..x1 * 1.3).log_scale(),
                (y0 / 2.0..y1 * 2.0).log_scale(),
            )
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(p.x_desc.as_str())
            .y_desc(p.y_desc.as_str())
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| short(*v))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        let front: Vec<(f64, f64)> = p.points.iter().filter(|q| q.on_front).map(at).collect();
        chart
            .draw_series(LineSeries::new(front, BLACK.stroke_width(2)))
            .map_err(e)?;
        let mut families: Vec<&str> = Vec::new();
        for q in &p.points {
            if !families.contains(&q.family.as_str()) {
                families.push(&q.family);
            }
        }
        for (k, f) in families.iter().enumerate() {
            let c = colour(f, k);
            let of = || p.points.iter().filter(move |q| q.family == *f);
            chart
                .draw_series(
                    of().filter(|q| q.rel_rms <= CLIP)
                        .map(|q| Circle::new(at(q), if q.on_front { 6 } else { 4 }, c.filled())),
                )
                .map_err(e)?;
            chart
                .draw_series(
                    of().filter(|q| q.rel_rms > CLIP)
                        .map(|q| TriangleMarker::new(at(q), 6, c.filled())),
                )
                .map_err(e)?;
        }
        // The legend beside the chart: the front, then one dot per family.
        let font = ("sans-serif", 13).into_font();
        let y = |k: usize| 48 + 20 * k as i32;
        legend_area
            .draw(&PathElement::new(
                vec![(8, y(0)), (26, y(0))],
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
        legend_area
            .draw(&Text::new("Pareto front", (32, y(0) - 7), font.clone()))
            .map_err(e)?;
        for (k, f) in families.iter().enumerate() {
            legend_area
                .draw(&Circle::new((17, y(k + 1)), 5, colour(f, k).filled()))
                .map_err(e)?;
            legend_area
                .draw(&Text::new(f.to_string(), (32, y(k + 1) - 7), font.clone()))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Writes the chart as SVG and PNG.
pub fn draw(panels: &[Panel], svg: &Path, png: &Path) -> std::io::Result<()> {
    register_font();
    let size = chart_size(panels.len());
    {
        let root = SVGBackend::new(svg, size).into_drawing_area();
        draw_panels(&root, panels).map_err(std::io::Error::other)?;
    }
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw_panels(&root, panels).map_err(std::io::Error::other)?;
    }
    image::RgbImage::from_raw(size.0, size.1, buf)
        .ok_or_else(|| std::io::Error::other("chart buffer size"))?
        .save(png)
        .map_err(std::io::Error::other)
}
