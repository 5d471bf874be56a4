//! Figures like the paper's Fig. 2-7, as SVG and PNG: the paths in the map with the obstacles
//! and six pose snapshots, the states over time, the controls over the first 30 s; and the
//! scaling study's time per update against the number of robots.

use crate::config::{ControllerKind, Mode};
use crate::error::Error;
use crate::scaling::Study;
use crate::scenario::{DT, OBSTACLES, OMEGA_BOUNDS, RC, SNAPSHOTS, V_BOUNDS};
use crate::sim::History;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Colours of robots 1..10 (robots 1..3 as in the paper's figures, then the rest of the
/// tab10 palette); robot `i` has `ROBOT_COLORS[i % 10]`.
pub const ROBOT_COLORS: [RGBColor; 10] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of robot `i` (0-based).
fn color(i: usize) -> RGBColor {
    ROBOT_COLORS[i % ROBOT_COLORS.len()]
}

/// Seconds of the closed loop shown in the control figures (paper, Fig. 6 and 7).
pub const CONTROL_WINDOW: f64 = 30.0;

type Drawn = Result<(), String>;

/// A figure that can be drawn on any plotters backend.
trait Figure {
    /// Pixel size.
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn;
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Writes `fig` as `dir/name.svg` and `dir/name.png`.
fn save<F: Figure>(fig: &F, dir: &Path, name: &str) -> Result<Vec<PathBuf>, Error> {
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |message| Error::Plot { path, message }
    };
    {
        let area = SVGBackend::new(&svg, fig.size()).into_drawing_area();
        fig.draw(&area)
            .and_then(|()| area.present().map_err(err))
            .map_err(fail(&svg))?;
    }
    {
        let area = BitMapBackend::new(&png, fig.size()).into_drawing_area();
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
    /// 820 px wide, as high as the map's aspect ratio asks (820 x 860 for the paper's map).
    fn size(&self) -> (u32, u32) {
        let s = &self.0.scenario;
        let ratio = (s.map_y.1 - s.map_y.0 + 0.4) / (s.map_x.1 - s.map_x.0 + 0.4);
        (820, 135 + (725.0 * ratio).round() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let h = self.0;
        let s = &h.scenario;
        let ((x0, x1), (y0, y1)) = (s.map_x, s.map_y);
        area.fill(&WHITE).map_err(err)?;
        let snaps: Vec<usize> = SNAPSHOTS.iter().map(|&j| j.min(h.len())).collect();
        let times: Vec<String> = snaps
            .iter()
            .map(|&j| format!("{}", (j as f64 * DT).round()))
            .collect();
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{} NMPC ({}): paths, snapshots at t = {} s{}",
                    title(h),
                    h.mode,
                    times.join(", "),
                    disturbance_note(h)
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .margin_right(25)
            .x_label_area_size(45)
            .y_label_area_size(50)
            .build_cartesian_2d(x0 - 0.2..x1 + 0.2, y0 - 0.2..y1 + 0.2)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .light_line_style(WHITE)
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        draw_map(&mut chart, s.map_x, s.map_y)?;
        for i in 0..h.robots() {
            let color = color(i);
            if h.disturbance.noise > 0.0 {
                // The positions the controllers measured, as dots beside the true path.
                let dots = chart
                    .draw_series(
                        (h.measured.iter())
                            .map(|m| Circle::new((m[i][0], m[i][1]), 2, color.mix(0.5).filled())),
                    )
                    .map_err(err)?;
                if i == 0 {
                    dots.label("measured").legend(|(x, y)| {
                        Circle::new((x + 10, y), 3, RGBColor(120, 120, 120).filled())
                    });
                }
            }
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
            let r = ellipse_outline(s.refs[i][0], s.refs[i][1], RC, RC);
            chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    r,
                    4,
                    3,
                    color.stroke_width(1),
                )))
                .map_err(err)?;
            for &j in &snaps {
                draw_pose(&mut chart, h.states[j][i], color)?;
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 16)?;
        Ok(())
    }
}

/// The axes of the paths figure.
type MapChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The map's edges and the obstacles, grey ellipses.
fn draw_map<'a, DB: DrawingBackend + 'a>(
    chart: &mut MapChart<'a, DB>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Drawn {
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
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
    Ok(())
}

/// A pose snapshot: the robot's disc of radius `RC` and an arrow along its heading.
fn draw_pose<'a, DB: DrawingBackend + 'a>(
    chart: &mut MapChart<'a, DB>,
    [x, y, th]: [f64; 3],
    color: RGBColor,
) -> Drawn {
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
    Ok(())
}

/// The disturbances of a run for a caption (nothing for an undisturbed run).
fn disturbance_note(h: &History) -> String {
    let d = &h.disturbance;
    if d.is_none() {
        String::new()
    } else {
        format!("; noise {}, wheels {}", d.noise, d.mismatch)
    }
}

fn title(h: &History) -> &'static str {
    match h.controller {
        ControllerKind::Centralized => "Centralized",
        ControllerKind::Distributed => "Distributed",
    }
}

/// The series' legend of `chart`, boxed on a light background, at `at` with `size`-point labels.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
    size: u32,
) -> Drawn {
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", size))
        .draw()
        .map_err(err)
}

/// One panel of a time plot: the robots' signals, optional dashed reference levels per robot
/// and dashed bounds.
struct Panel<'a> {
    label: &'a str,
    /// Robot `i`'s samples `(t, value)`.
    series: Vec<Vec<(f64, f64)>>,
    /// Per-robot reference levels, drawn dashed in the robot's colour.
    refs: Option<Vec<f64>>,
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
    for (i, series) in p.series.iter().enumerate() {
        let color = color(i);
        if let Some(r) = &p.refs {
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
                series.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("robot {}", i + 1))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if legend {
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 14)?;
    }
    Ok(())
}

/// A titled figure of `rows` panels stacked vertically, panel `c` given by `panel(c)`; the
/// legend goes on panel `legend`.
fn draw_panels<'p, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heading: &str,
    rows: usize,
    legend: usize,
    panel: impl Fn(usize) -> Panel<'p>,
) -> Drawn {
    area.fill(&WHITE).map_err(err)?;
    let area = area.titled(heading, ("sans-serif", 22)).map_err(err)?;
    for (c, cell) in area.split_evenly((rows, 1)).iter().enumerate() {
        draw_panel(cell, &panel(c), c == legend)?;
    }
    Ok(())
}

/// States over time (paper, Fig. 4 and 5).
struct States<'a>(&'a History);

impl Figure for States<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 960)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let h = self.0;
        let t_end = (h.len() as f64 * DT).max(DT);
        let labels = ["x [m]", "y [m]", "theta [rad]"];
        let heading = format!("{} NMPC ({}): states", title(h), h.mode);
        draw_panels(area, &heading, 3, 2, |c| Panel {
            label: labels[c],
            series: (0..h.robots())
                .map(|i| {
                    h.states
                        .iter()
                        .enumerate()
                        .map(|(j, s)| (j as f64 * DT, s[i][c]))
                        .collect()
                })
                .collect(),
            refs: Some(h.scenario.refs.iter().map(|r| r[c]).collect()),
            bounds: None,
            t_end,
        })
    }
}

/// Controls over the first 30 s, held over each interval (paper, Fig. 6 and 7).
struct Controls<'a>(&'a History);

impl Figure for Controls<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 700)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let h = self.0;
        let steps = ((CONTROL_WINDOW / DT).round() as usize).min(h.len());
        let t_end = (steps as f64 * DT).max(DT);
        let labels = ["v [m/s]", "omega [rad/s]"];
        let bounds = [V_BOUNDS, OMEGA_BOUNDS];
        let heading = format!(
            "{} NMPC ({}): controls, first {} s",
            title(h),
            h.mode,
            CONTROL_WINDOW
        );
        draw_panels(area, &heading, 2, 0, |c| Panel {
            label: labels[c],
            series: (0..h.robots())
                .map(|i| {
                    h.controls[..steps]
                        .iter()
                        .enumerate()
                        .flat_map(|(j, u)| {
                            let t = j as f64 * DT;
                            [(t, u[i][c]), (t + DT, u[i][c])]
                        })
                        .collect()
                })
                .collect(),
            refs: None,
            bounds: Some(bounds[c]),
            t_end,
        })
    }
}

/// Writes the three figures of one run into `dir` as `<controller>_paths`, `_states` and
/// `_controls`, each `.svg` and `.png`; returns the files written.
pub fn figures(h: &History, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let stem = h.controller.name();
    let mut files = save(&Paths(h), dir, &format!("{stem}_paths"))?;
    files.extend(save(&States(h), dir, &format!("{stem}_states"))?);
    files.extend(save(&Controls(h), dir, &format!("{stem}_controls"))?);
    Ok(files)
}

/// The scaling study: mean time per update against the number of robots, log-log, one curve
/// per series with its growth exponent in the legend and its fitted power law dotted.
struct Scaling<'a>(&'a Study);

impl Figure for Scaling<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 660)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let study = self.0;
        area.fill(&WHITE).map_err(err)?;
        let series = study.series();
        let all: Vec<(f64, f64)> = series.iter().flat_map(|&s| study.points(s)).collect();
        let fold = |f: fn(f64, f64) -> f64, init: f64, pick: fn(&(f64, f64)) -> f64| {
            all.iter().map(pick).fold(init, f)
        };
        let (k0, k1) = (
            fold(f64::min, f64::INFINITY, |p| p.0),
            fold(f64::max, f64::NEG_INFINITY, |p| p.0),
        );
        let (t0, t1) = (
            fold(f64::min, f64::INFINITY, |p| p.1),
            fold(f64::max, f64::NEG_INFINITY, |p| p.1),
        );
        let (k0, k1, t0, t1) = if k0.is_finite() && t0 > 0.0 {
            (k0, k1, t0, t1)
        } else {
            (1.0, 10.0, 0.1, 10.0)
        };
        // Ticks at the sizes run.
        let mut sizes: Vec<f64> = all.iter().map(|p| p.0).collect();
        sizes.sort_by(f64::total_cmp);
        sizes.dedup();
        let mut chart = ChartBuilder::on(area)
            .caption(
                "Time per update against the number of robots (log-log)",
                ("sans-serif", 22),
            )
            .margin(15)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (0.85 * k0..1.15 * k1).log_scale().with_key_points(sizes),
                (t0 / 2.0..t1 * 2.0).log_scale(),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("robots K")
            .y_desc("time per update [ms]")
            .x_label_formatter(&|k| format!("{k:.0}"))
            .y_label_formatter(&|t| format!("{t}"))
            .light_line_style(RGBColor(235, 235, 235))
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        for s in series {
            let color = match (s.controller, s.summed) {
                (ControllerKind::Centralized, _) => RGBColor(214, 39, 40),
                (ControllerKind::Distributed, false) => RGBColor(31, 119, 180),
                (ControllerKind::Distributed, true) => RGBColor(44, 160, 44),
            };
            let pts = study.points(s);
            let p = study.exponent(s);
            let label = match p {
                Some(p) => format!("{}: p = {p:.2}", s.label()),
                None => s.label(),
            };
            let style = color.stroke_width(2);
            if s.mode == Mode::Sqp {
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), style).point_size(4))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
            } else {
                chart
                    .draw_series(DashedLineSeries::new(pts.iter().copied(), 8, 5, style))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 3, style)
                    });

                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, 4, color.filled())))
                    .map_err(err)?;
            }
            // The fitted power law through the points' log-mean.
            if let (Some(p), false) = (p, pts.is_empty()) {
                let n = pts.len() as f64;
                let lk = pts.iter().map(|q| q.0.ln()).sum::<f64>() / n;
                let lt = pts.iter().map(|q| q.1.ln()).sum::<f64>() / n;
                let fit = |k: f64| (lt + p * (k.ln() - lk)).exp();
                let (a, b) = (pts[0].0, pts[pts.len() - 1].0);
                let line = (0..=20).map(|m| {
                    let k = a * (b / a).powf(m as f64 / 20.0);
                    (k, fit(k))
                });
                chart
                    .draw_series(DashedLineSeries::new(
                        line,
                        2,
                        4,
                        color.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 16)?;
        Ok(())
    }
}

/// Writes the scaling figure into `dir` as `scaling.svg` and `scaling.png`; returns the files
/// written.
pub fn scaling(study: &Study, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    save(&Scaling(study), dir, "scaling")
}

/// The estimation error of a closed loop with moving horizon estimation
/// ([`crate::estimate::closed_loop`]): each robot's position error of the measurements and of
/// the estimates (the noise's standard deviation dashed), and the estimated slips (the
/// delivered fraction dashed).
struct Estimation<'a>(
    &'a crate::estimate::EstimatedRun,
    &'a crate::config::Disturbance,
);

impl Figure for Estimation<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 960)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let (run, d) = (self.0, self.1);
        let t_end = (run.estimates.len() as f64 * DT).max(DT);
        let error = |j: usize, i: usize, p: &[f64; 3]| {
            (p[0] - run.states[j][i][0]).hypot(p[1] - run.states[j][i][1])
        };
        let series = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<(f64, f64)>> {
            (0..3)
                .map(|i| {
                    (0..run.estimates.len())
                        .map(|j| (j as f64 * DT, f(j, i)))
                        .collect()
                })
                .collect()
        };
        let labels = [
            "measured position error [m]",
            "estimated position error [m]",
            "estimated slip",
        ];
        let heading = format!(
            "Moving horizon estimation: noise {} m, wheels deliver {}",
            d.noise, d.mismatch
        );
        draw_panels(area, &heading, 3, 2, |c| Panel {
            label: labels[c],
            series: match c {
                0 => series(&|j, i| error(j, i, &run.measured[j][i])),
                1 => series(&|j, i| error(j, i, &run.estimates[j][i].pose)),
                _ => series(&|j, i| run.estimates[j][i].slip),
            },
            refs: (c == 2).then(|| vec![d.mismatch; 3]),
            bounds: (c < 2).then_some((0.0, d.noise)),
            t_end,
        })
    }
}

/// Writes the estimation figure of `run` as `dir/estimation.svg` and `.png`.
pub fn estimation(
    run: &crate::estimate::EstimatedRun,
    disturbance: &crate::config::Disturbance,
    dir: &Path,
) -> Result<Vec<PathBuf>, Error> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    save(&Estimation(run, disturbance), dir, "estimation")
}
