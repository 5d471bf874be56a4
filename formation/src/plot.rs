//! Figures like the paper's Fig. 2-7, as SVG and PNG: the paths in the map with the obstacles
//! and six pose snapshots, the states over time, the controls over the first 30 s.

use crate::scenario::{DT, K, MAP, OBSTACLES, OMEGA_BOUNDS, RC, REFS, SNAPSHOTS, V_BOUNDS};
use crate::sim::History;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw `{}`: {message}", path.display())]
pub struct PlotError {
    /// The file being written.
    pub path: PathBuf,
    /// What the plotting backend said.
    pub message: String,
}

/// Colours of robots 1..3.
pub const ROBOT_COLORS: [RGBColor; K] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
];

/// Seconds of the closed loop shown in the control figures (paper, Fig. 6 and 7).
pub const CONTROL_WINDOW: f64 = 30.0;

type Drawn = Result<(), String>;

/// A figure that can be drawn on any plotters backend.
trait Figure {
    /// Pixel size.
    const SIZE: (u32, u32);
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn;
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Writes `fig` as `dir/name.svg` and `dir/name.png`.
fn save<F: Figure>(fig: &F, dir: &Path, name: &str) -> Result<Vec<PathBuf>, PlotError> {
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |message| PlotError { path, message }
    };
    {
        let area = SVGBackend::new(&svg, F::SIZE).into_drawing_area();
        fig.draw(&area)
            .and_then(|()| area.present().map_err(err))
            .map_err(fail(&svg))?;
    }
    {
        let area = BitMapBackend::new(&png, F::SIZE).into_drawing_area();
        fig.draw(&area)
            .and_then(|()| area.present().map_err(err))
            .map_err(fail(&png))?;
    }
    Ok(vec![svg, png])
}

/// Points of an ellipse's outline, closed.
fn ellipse_outline(x: f64, y: f64, a: f64, b: f64) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|m| {
            let s = m as f64 / 120.0 * std::f64::consts::TAU;
            (x + a * s.cos(), y + b * s.sin())
        })
        .collect()
}

/// Paths in the map (paper, Fig. 2 and 3).
struct Paths<'a>(&'a History);

impl Figure for Paths<'_> {
    const SIZE: (u32, u32) = (820, 860);

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let h = self.0;
        area.fill(&WHITE).map_err(err)?;
        let snaps: Vec<usize> = SNAPSHOTS.iter().map(|&j| j.min(h.len())).collect();
        let times: Vec<String> = snaps
            .iter()
            .map(|&j| format!("{}", (j as f64 * DT).round()))
            .collect();
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{} NMPC ({}): paths, snapshots at t = {} s",
                    title(h),
                    h.mode,
                    times.join(", ")
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .margin_right(25)
            .x_label_area_size(45)
            .y_label_area_size(50)
            .build_cartesian_2d(MAP.0 - 0.2..MAP.1 + 0.2, MAP.0 - 0.2..MAP.1 + 0.2)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .light_line_style(WHITE)
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        // Map margins.
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![
                    (MAP.0, MAP.0),
                    (MAP.1, MAP.0),
                    (MAP.1, MAP.1),
                    (MAP.0, MAP.1),
                    (MAP.0, MAP.0),
                ],
                BLACK.stroke_width(2),
            )))
            .map_err(err)?;
        for o in &OBSTACLES {
            let pts = ellipse_outline(o.x, o.y, o.a, o.b);
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts.clone(),
                    RGBColor(190, 190, 190).filled(),
                )))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    pts,
                    BLACK.stroke_width(1),
                )))
                .map_err(err)?;
        }
        for i in 0..K {
            let color = ROBOT_COLORS[i];
            chart
                .draw_series(LineSeries::new(
                    h.states.iter().map(|s| (s[i][0], s[i][1])),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("robot {}", i + 1))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            // Reference pose: a dashed circle of radius Rc.
            let r = ellipse_outline(REFS[i][0], REFS[i][1], RC, RC);
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    r,
                    4,
                    3,
                    color.stroke_width(1),
                )))
                .map_err(err)?;
            for &j in &snaps {
                let [x, y, th] = h.states[j][i];
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ellipse_outline(x, y, RC, RC),
                        color.mix(0.6).stroke_width(1),
                    )))
                    .map_err(err)?;
                let (tx, ty) = (x + 0.42 * th.cos(), y + 0.42 * th.sin());
                let (nx, ny) = (-th.sin(), th.cos());
                let back = (x + 0.26 * th.cos(), y + 0.26 * th.sin());
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x, y), back],
                        color.stroke_width(2),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        vec![
                            (tx, ty),
                            (back.0 + 0.09 * nx, back.1 + 0.09 * ny),
                            (back.0 - 0.09 * nx, back.1 - 0.09 * ny),
                        ],
                        color.filled(),
                    )))
                    .map_err(err)?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

fn title(h: &History) -> &'static str {
    match h.controller {
        crate::sim::ControllerKind::Centralized => "Centralized",
        crate::sim::ControllerKind::Distributed => "Distributed",
    }
}

/// One panel of a time plot: the robots' signals, optional dashed reference levels per robot
/// and dashed bounds.
struct Panel<'a> {
    label: &'a str,
    /// Robot `i`'s samples `(t, value)`.
    series: [Vec<(f64, f64)>; K],
    /// Per-robot reference levels, drawn dashed in the robot's colour.
    refs: Option<[f64; K]>,
    /// Bounds, drawn dashed in black.
    bounds: Option<(f64, f64)>,
    t_end: f64,
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel, legend: bool) -> Drawn {
    let values = p
        .series
        .iter()
        .flatten()
        .map(|s| s.1)
        .chain(p.refs.iter().flatten().copied())
        .chain(p.bounds.iter().flat_map(|b| [b.0, b.1]));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = 0.08 * (hi - lo).max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(30)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..p.t_end, lo - pad..hi + pad)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(p.label)
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    if let Some((b0, b1)) = p.bounds {
        for b in [b0, b1] {
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    vec![(0.0, b), (p.t_end, b)],
                    6,
                    4,
                    BLACK.stroke_width(1),
                )))
                .map_err(err)?;
        }
    }
    for i in 0..K {
        let color = ROBOT_COLORS[i];
        if let Some(r) = p.refs {
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    vec![(0.0, r[i]), (p.t_end, r[i])],
                    6,
                    4,
                    color.mix(0.7).stroke_width(1),
                )))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                p.series[i].iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("robot {}", i + 1))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// States over time (paper, Fig. 4 and 5).
struct States<'a>(&'a History);

impl Figure for States<'_> {
    const SIZE: (u32, u32) = (900, 960);

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let h = self.0;
        area.fill(&WHITE).map_err(err)?;
        let area = area
            .titled(
                &format!("{} NMPC ({}): states", title(h), h.mode),
                ("sans-serif", 22),
            )
            .map_err(err)?;
        let t_end = (h.len() as f64 * DT).max(DT);
        let labels = ["x [m]", "y [m]", "theta [rad]"];
        for (c, panel) in area.split_evenly((3, 1)).iter().enumerate() {
            let p = Panel {
                label: labels[c],
                series: core::array::from_fn(|i| {
                    h.states
                        .iter()
                        .enumerate()
                        .map(|(j, s)| (j as f64 * DT, s[i][c]))
                        .collect()
                }),
                refs: Some(core::array::from_fn(|i| REFS[i][c])),
                bounds: None,
                t_end,
            };
            draw_panel(panel, &p, c == 2)?;
        }
        Ok(())
    }
}

/// Controls over the first 30 s, held over each interval (paper, Fig. 6 and 7).
struct Controls<'a>(&'a History);

impl Figure for Controls<'_> {
    const SIZE: (u32, u32) = (900, 700);

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let h = self.0;
        area.fill(&WHITE).map_err(err)?;
        let area = area
            .titled(
                &format!(
                    "{} NMPC ({}): controls, first {} s",
                    title(h),
                    h.mode,
                    CONTROL_WINDOW
                ),
                ("sans-serif", 22),
            )
            .map_err(err)?;
        let steps = ((CONTROL_WINDOW / DT).round() as usize).min(h.len());
        let t_end = (steps as f64 * DT).max(DT);
        let labels = ["v [m/s]", "omega [rad/s]"];
        let bounds = [V_BOUNDS, OMEGA_BOUNDS];
        for (c, panel) in area.split_evenly((2, 1)).iter().enumerate() {
            let p = Panel {
                label: labels[c],
                series: core::array::from_fn(|i| {
                    h.controls[..steps]
                        .iter()
                        .enumerate()
                        .flat_map(|(j, u)| {
                            let t = j as f64 * DT;
                            [(t, u[i][c]), (t + DT, u[i][c])]
                        })
                        .collect()
                }),
                refs: None,
                bounds: Some(bounds[c]),
                t_end,
            };
            draw_panel(panel, &p, c == 0)?;
        }
        Ok(())
    }
}

/// Writes the three figures of one run into `dir` as `<controller>_paths`, `_states` and
/// `_controls`, each `.svg` and `.png`; returns the files written.
pub fn figures(h: &History, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let stem = h.controller.name();
    let mut files = save(&Paths(h), dir, &format!("{stem}_paths"))?;
    files.extend(save(&States(h), dir, &format!("{stem}_states"))?);
    files.extend(save(&Controls(h), dir, &format!("{stem}_controls"))?);
    Ok(files)
}
