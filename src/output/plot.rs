//! PNG line plots with plotters. The font is bundled (DejaVu Sans, assets/fonts, its
//! licence beside it) and drawn by plotters' pure-Rust `ab_glyph` backend, so a machine
//! without system font libraries draws the same labels.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .unwrap_or_else(|_| panic!("the bundled DejaVu Sans font is valid TrueType"));
    });
}

/// A tick label: plain for moderate magnitudes, scientific otherwise (1/m resistances).
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-3..1e4).contains(&a) {
        format!("{v:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// One curve of a plot.
pub struct Series<'a> {
    pub label: &'a str,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
}

/// Draws `series` into a 900 × 600 PNG at `path`; `log_x` for a logarithmic abscissa.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
) -> anyhow::Result<()> {
    register_font();
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    anyhow::ensure!(x0 <= x1, "nothing to plot in {}", path.display());
    // A single abscissa (one row): a range around it.
    let (x0, x1) = if x0 < x1 {
        (x0, x1)
    } else {
        let d = 0.5 * x0.abs().max(1e-300);
        (x0 - d, x1 + d)
    };
    let pad = 0.05 * (y1 - y0).max(1e-300);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .y_label_formatter(&|v: &f64| tick(*v))
                .label_style(("sans-serif", 15))
                .draw()?;
            for s in series {
                let color = s.color;
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))?
                    .label(s.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()?;
        }};
    }
    if log_x {
        draw!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?);
    } else {
        draw!(builder.build_cartesian_2d(x0..x1, y0..y1)?);
    }
    root.present()?;
    Ok(())
}

/// A side view of the particles (projected along z onto the x–y plane) around the
/// membrane: the slab in grey with the pores' y-bands open, each particle a disk of its
/// radius. `particles`: (x, y, radius), m; `pore_bands`: (y0, y1) of the pore openings.
#[allow(clippy::too_many_arguments)]
pub fn particle_picture(
    path: &Path,
    title: &str,
    length: [f64; 2],
    slab: (f64, f64),
    pore_bands: &[(f64, f64)],
    particles: &[(f64, f64, f64)],
) -> anyhow::Result<()> {
    register_font();
    let [lx, ly] = length;
    // The y range reaches a radius past each periodic edge, so that a particle centred
    // near one is drawn whole, inside the plot and clear of the title.
    let pad = particles.iter().map(|p| p.2).fold(0.0, f64::max);
    let width = 1200u32;
    let plot_w = width - 90;
    let plot_h = ((f64::from(plot_w) * (ly + 2.0 * pad) / lx).round() as u32).max(100);
    let root = BitMapBackend::new(path, (width, plot_h + 110)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..lx * 1e6, -pad * 1e6..(ly + pad) * 1e6)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (µm), flow →")
        .y_desc("y (µm)")
        .label_style(("sans-serif", 14))
        .draw()?;
    let grey = RGBColor(150, 150, 150);
    // The section's periodic edges, where the padding begins.
    for y in [0.0, ly * 1e6] {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, y), (lx * 1e6, y)],
            RGBColor(200, 200, 200).stroke_width(1),
        )))?;
    }
    let mut edges = vec![0.0];
    for &(a, b) in pore_bands {
        edges.push(a.max(0.0));
        edges.push(b.min(ly));
    }
    edges.push(ly);
    for pair in edges.chunks(2) {
        if pair[1] > pair[0] {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(slab.0 * 1e6, pair[0] * 1e6), (slab.1 * 1e6, pair[1] * 1e6)],
                grey.filled(),
            )))?;
        }
    }
    let px_per_m = f64::from(plot_w) / lx;
    let fill = RGBColor(30, 90, 200).mix(0.6);
    chart.draw_series(particles.iter().map(|&(x, y, r)| {
        Circle::new(
            (x * 1e6, y * 1e6),
            (r * px_per_m).round().max(1.0) as i32,
            fill.filled(),
        )
    }))?;
    chart.draw_series(particles.iter().map(|&(x, y, r)| {
        Circle::new(
            (x * 1e6, y * 1e6),
            (r * px_per_m).round().max(1.0) as i32,
            BLACK.stroke_width(1),
        )
    }))?;
    root.present()?;
    Ok(())
}
