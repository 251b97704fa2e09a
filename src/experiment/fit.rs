//! Power-law fits `e = a v^b` over velocity windows, with uncertainties.
//!
//! Weighted least squares of `ln e = ln a + b ln v`. With per-point errors σ_e the weights are
//! `(e/σ_e)²` and the parameter covariance is `(XᵀWX)⁻¹` scaled by the reduced χ² when that
//! exceeds one (errors underestimated); without errors the fit is unweighted and the covariance
//! is scaled by the residual variance.

use serde::Serialize;

/// Result of a power-law fit.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct PowerLaw {
    /// Prefactor a (units of e at v = 1 m/s).
    pub a: f64,
    /// Standard error of a.
    pub a_err: f64,
    /// Exponent b.
    pub b: f64,
    /// Standard error of b.
    pub b_err: f64,
    /// Points used.
    pub points: usize,
    /// Reduced χ² (weighted) or residual variance of ln e (unweighted).
    pub reduced_chi2: f64,
    /// Window [v_min, v_max] (m/s).
    pub v_min: f64,
    pub v_max: f64,
}

/// Fit `e = a v^b` to (v, e, σ_e) with v in [v_min, v_max]; σ_e ≤ 0 or NaN means "unknown"
/// (then the fit is unweighted). Returns None with fewer than 3 usable points.
pub fn power_law(points: &[(f64, f64, f64)], v_min: f64, v_max: f64) -> Option<PowerLaw> {
    let use_: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|(v, e, _)| *v >= v_min && *v <= v_max && *v > 0.0 && *e > 0.0 && e.is_finite())
        .collect();
    let n = use_.len();
    if n < 3 {
        return None;
    }
    let weighted = use_.iter().all(|(_, _, s)| *s > 0.0 && s.is_finite());
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (v, e, s) in &use_ {
        let w = if weighted { (e / s).powi(2) } else { 1.0 };
        let (x, y) = (v.ln(), e.ln());
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let det = sw * sxx - sx * sx;
    if det <= 0.0 {
        return None;
    }
    let b = (sw * sxy - sx * sy) / det;
    let ln_a = (sxx * sy - sx * sxy) / det;
    let mut chi2 = 0.0;
    for (v, e, s) in &use_ {
        let w = if weighted { (e / s).powi(2) } else { 1.0 };
        let r = e.ln() - ln_a - b * v.ln();
        chi2 += w * r * r;
    }
    let red = chi2 / (n as f64 - 2.0);
    let scale = if weighted { red.max(1.0) } else { red };
    let var_b = sw / det * scale;
    let var_ln_a = sxx / det * scale;
    let a = ln_a.exp();
    Some(PowerLaw {
        a,
        a_err: a * var_ln_a.sqrt(),
        b,
        b_err: var_b.sqrt(),
        points: n,
        reduced_chi2: red,
        v_min,
        v_max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_and_b_from_noisy_synthetic_data() {
        // e = 0.4 v^-0.25 with 2 % log-normal-ish noise from a fixed LCG
        let mut s: u64 = 99;
        let mut gauss = || {
            let mut u = 0.0;
            for _ in 0..12 {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                u += (s >> 11) as f64 / (1u64 << 53) as f64;
            }
            u - 6.0
        };
        let pts: Vec<(f64, f64, f64)> = (0..40)
            .map(|k| {
                let v = 0.01 * 1.12f64.powi(k);
                let e = 0.4 * v.powf(-0.25) * (1.0 + 0.02 * gauss());
                (v, e, 0.02 * e)
            })
            .collect();
        let f = power_law(&pts, 0.0, 1e9).unwrap();
        assert!((f.b + 0.25).abs() < 3.0 * f.b_err, "{f:?}");
        assert!((f.a - 0.4).abs() < 3.0 * f.a_err, "{f:?}");
        assert!(f.b_err > 0.001 && f.b_err < 0.02, "{f:?}");
        assert!(f.reduced_chi2 > 0.3 && f.reduced_chi2 < 3.0);
        // unweighted gives the same centre within errors
        let pts2: Vec<_> = pts.iter().map(|&(v, e, _)| (v, e, 0.0)).collect();
        let g = power_law(&pts2, 0.0, 1e9).unwrap();
        assert!((g.b - f.b).abs() < f.b_err);
        // windows select points
        let w = power_law(&pts, 0.05, 0.2).unwrap();
        assert!(w.points < 40 && w.points >= 3);
        assert!(power_law(&pts, 10.0, 20.0).is_none());
    }

    #[test]
    fn exact_power_law_is_exact() {
        let pts: Vec<(f64, f64, f64)> = [0.1, 0.2, 0.4, 0.8]
            .iter()
            .map(|&v| (v, 2.0 * f64::powf(v, 0.5), 0.0))
            .collect();
        let f = power_law(&pts, 0.0, 1.0).unwrap();
        assert!((f.b - 0.5).abs() < 1e-12 && (f.a - 2.0).abs() < 1e-12);
        assert!(f.b_err < 1e-10);
    }
}

/// Fit of the Thornton–Ning yield velocity v_y to measured e(v).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct ThorntonNingFit {
    /// Yield velocity (m/s).
    pub v_y: f64,
    /// Standard error of v_y from the curvature of χ² (scaled by the reduced χ² when > 1).
    pub v_y_err: f64,
    /// Points used.
    pub points: usize,
    /// Reduced χ² (weighted) or mean squared residual of e (unweighted).
    pub reduced_chi2: f64,
}

fn tn_chi2(points: &[(f64, f64, f64)], v_y: f64, weighted: bool) -> f64 {
    points
        .iter()
        .map(|&(v, e, s)| {
            let r = e - crate::theory::tn_restitution(v, v_y);
            let w = if weighted { 1.0 / (s * s) } else { 1.0 };
            w * r * r
        })
        .sum()
}

/// Fit v_y of the textbook Thornton–Ning e(v) (Thornton & Ning 1998) to (v, e, σ_e) points
/// (σ ≤ 0: unweighted). Golden-section search on ln v_y over [min v/1e3, 10 max v].
pub fn thornton_ning(points: &[(f64, f64, f64)]) -> Option<ThorntonNingFit> {
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .cloned()
        .filter(|(v, e, _)| *v > 0.0 && e.is_finite() && v.is_finite())
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let weighted = pts.iter().all(|(_, _, s)| *s > 0.0 && s.is_finite());
    let vmin = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let vmax = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    let f = |x: f64| tn_chi2(&pts, x.exp(), weighted);
    // coarse scan, then golden section around the best cell
    let (lo0, hi0) = ((vmin / 1e3).ln(), (10.0 * vmax).ln());
    let n = 400;
    let mut best = (f64::INFINITY, lo0);
    for k in 0..=n {
        let x = lo0 + (hi0 - lo0) * k as f64 / n as f64;
        let c = f(x);
        if c < best.0 {
            best = (c, x);
        }
    }
    let h = (hi0 - lo0) / n as f64;
    let (mut a, mut b) = (best.1 - h, best.1 + h);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let x = 0.5 * (a + b);
    let v_y = x.exp();
    let chi2 = f(x);
    let dof = (pts.len() as f64 - 1.0).max(1.0);
    let red = chi2 / dof;
    // curvature of χ² in v_y
    let dv = 1e-3 * v_y;
    let g2 = |v: f64| tn_chi2(&pts, v, weighted);
    let curv = (g2(v_y + dv) - 2.0 * g2(v_y) + g2(v_y - dv)) / (dv * dv);
    let scale = if weighted { red.max(1.0) } else { red };
    let v_y_err = if curv > 0.0 {
        (2.0 / curv * scale).sqrt()
    } else {
        f64::NAN
    };
    Some(ThorntonNingFit {
        v_y,
        v_y_err,
        points: pts.len(),
        reduced_chi2: red,
    })
}

/// The plot of `dustmd fit thornton-ning`: the data with 2σ error bars, the fitted textbook
/// e(v) and its high-speed asymptote 1.185 (v/v_y)^(−1/4) (above v_y), on log axes over
/// [0.8 min(v_min, v_y), 1.25 v_max].
pub fn thornton_ning_plot(
    pts: &[(f64, f64, f64)],
    f: &ThorntonNingFit,
) -> crate::output::svg::Plot {
    use crate::output::svg::{Plot, Series, Style, COLORS};
    let vmin = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let vmax = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    let (lo, hi) = (vmin.min(f.v_y) * 0.8, vmax * 1.25);
    let grid = |g: &dyn Fn(f64) -> f64| -> Vec<(f64, f64, f64)> {
        (0..=60)
            .map(|k| {
                let v = lo * (hi / lo).powf(k as f64 / 60.0);
                (v, g(v), 0.0)
            })
            .collect()
    };
    Plot {
        title: format!(
            "Thornton–Ning fit: v_y = {:.4} ± {:.4} m/s",
            f.v_y, f.v_y_err
        ),
        x_label: "impact speed v (m/s)".into(),
        y_label: "e".into(),
        x_log: true,
        y_log: true,
        series: vec![
            Series {
                name: "data".into(),
                points: pts.iter().map(|&(v, e, s)| (v, e, 2.0 * s)).collect(),
                style: Style::Points,
                color: COLORS[0],
            },
            Series {
                name: "Thornton–Ning".into(),
                points: grid(&|v| crate::theory::tn_restitution(v, f.v_y)),
                style: Style::Line,
                color: COLORS[1],
            },
            Series {
                name: "1.185 (v/v_y)^-1/4".into(),
                points: grid(&|v| crate::theory::tn_restitution_asymptote(v, f.v_y))
                    .into_iter()
                    .filter(|p| p.0 > f.v_y)
                    .collect(),
                style: Style::Dashed,
                color: COLORS[2],
            },
        ],
    }
}

/// Read (v, e[, σ]) from a CSV with a header naming `v`/`velocity` and a restitution column:
/// `e_v`/`e_v_mean` when present (σ from `sigma`/`e_v_err`, or `e_v_err2` halved), otherwise
/// `e`/`e_mean` (σ from `sigma`/`e_err`/`e_err2`); the sweep's summary.csv gives e_v.
pub fn read_points(path: &std::path::Path) -> crate::error::Result<Vec<(f64, f64, f64)>> {
    use crate::error::Error;
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let head = rd
        .headers()
        .map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?
        .clone();
    let col = |names: &[&str]| head.iter().position(|h| names.contains(&h.trim()));
    let cv = col(&["v", "velocity"]).ok_or_else(|| Error::Output {
        path: path.to_path_buf(),
        message: "no velocity column (header `v` or `velocity`, m/s)".into(),
    })?;
    // e_v (translational, the study's observable) first, then e
    let (ce, err, err2) = match col(&["e_v", "e_v_mean"]) {
        Some(c) => (Some(c), "e_v_err", "e_v_err2"),
        None => (col(&["e", "e_mean"]), "e_err", "e_err2"),
    };
    let ce = ce.ok_or_else(|| Error::Output {
        path: path.to_path_buf(),
        message: "no restitution column (header `e_v`, `e_v_mean`, `e` or `e_mean`)".into(),
    })?;
    let (cs, half) = match (col(&["sigma", err]), col(&[err2])) {
        (Some(c), _) => (Some(c), false),
        (None, Some(c)) => (Some(c), true),
        _ => (None, false),
    };
    let mut out = vec![];
    for (k, r) in rd.records().enumerate() {
        let r = r.map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: format!("row {}: {e}", k + 2),
        })?;
        let num = |c: usize| -> crate::error::Result<f64> {
            let s = r.get(c).unwrap_or("").trim();
            s.parse::<f64>().map_err(|_| Error::Output {
                path: path.to_path_buf(),
                message: format!("row {}, column {}: `{s}` is not a number", k + 2, c + 1),
            })
        };
        let s = match cs {
            Some(c) => num(c)
                .map(|x| if half { 0.5 * x } else { x })
                .unwrap_or(0.0),
            None => 0.0,
        };
        let e = num(ce)?;
        if e.is_finite() {
            out.push((num(cv)?, e, s));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tn_tests {
    use super::*;

    #[test]
    fn recovers_the_yield_velocity_of_synthetic_data() {
        let vy = 0.72;
        let pts: Vec<(f64, f64, f64)> = [1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 13.0, 20.0]
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let noise = 0.005 * ((k as f64 * 1.7).sin());
                (v, crate::theory::tn_restitution(v, vy) + noise, 0.005)
            })
            .collect();
        let f = thornton_ning(&pts).unwrap();
        assert!((f.v_y - vy).abs() < 3.0 * f.v_y_err.max(1e-3), "{f:?}");
        assert!(f.v_y_err < 0.05);
        let exact: Vec<_> = pts
            .iter()
            .map(|&(v, _, _)| (v, crate::theory::tn_restitution(v, vy), 0.0))
            .collect();
        let g = thornton_ning(&exact).unwrap();
        assert!((g.v_y / vy - 1.0).abs() < 1e-6, "{g:?}");
    }

    #[test]
    fn plot_shows_data_fit_and_asymptote_above_the_yield_velocity() {
        let vy = 0.72;
        let pts: Vec<(f64, f64, f64)> = [1.0, 2.0, 5.0]
            .iter()
            .map(|&v| (v, crate::theory::tn_restitution(v, vy), 0.01))
            .collect();
        let f = thornton_ning(&pts).unwrap();
        let p = thornton_ning_plot(&pts, &f);
        assert!(
            p.x_log && p.y_log && p.title.contains("v_y = "),
            "{}",
            p.title
        );
        let [data, model, asymptote] = &p.series[..] else {
            panic!("{} series", p.series.len());
        };
        // the data with 2σ error bars
        assert_eq!(
            data.points,
            vec![
                (1.0, pts[0].1, 0.02),
                (2.0, pts[1].1, 0.02),
                (5.0, pts[2].1, 0.02)
            ]
        );
        // the fitted law over [0.8 min(v_min, v_y), 1.25 v_max]
        let (lo, hi) = (0.8 * f.v_y.min(1.0), 1.25 * 5.0);
        assert_eq!(model.points.len(), 61);
        assert!(
            (model.points[0].0 / lo - 1.0).abs() < 1e-12
                && (model.points[60].0 / hi - 1.0).abs() < 1e-12
        );
        for &(v, e, _) in &model.points {
            assert_eq!(e, crate::theory::tn_restitution(v, f.v_y));
        }
        assert!(!asymptote.points.is_empty());
        assert!(asymptote.points.iter().all(|p| p.0 > f.v_y));
    }
}
