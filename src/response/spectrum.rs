//! Track spectra: one-sided power spectral densities of the track's
//! irregularities against the spatial wavenumber Ω, in the models' units
//! (alignment and gauge in ft²/(rad/ft), cross-level in rad²/(rad/ft)).
//!
//! * FRA track classes 1–6 (`fra1` … `fra6`), in the form of the FRA's
//!   analytical track descriptions (Hamid, Rasmussen, Baluja and Yang,
//!   *Analytical Descriptions of Track Geometry Variations*, DOT/FRA/ORD-83/03.1,
//!   1983) as written with per-class coefficients in Garg and Dukkipati,
//!   *Dynamics of Railway Vehicle Systems*, Academic Press, 1984 (and widely
//!   reproduced since): with Ω in rad/m, A in cm²·rad/m, k = 0.25,
//!   alignment S_a(Ω) = k A_a Ωc² / (Ω² (Ω² + Ωc²)),
//!   cross-level S_c(Ω) = 4 k A_v Ωc² / ((Ω² + Ωc²)(Ω² + Ωs²)) (cm²/(rad/m), the
//!   rails' difference in elevation; here divided by the square of 1.5 m, the
//!   distance between the contact points of standard-gauge track, for the
//!   roll angle), coefficients in [`FRA`]. The values were not checked against
//!   the FRA report itself here.
//! * ORE B176 / ERRI low and high levels (`ore-low`, `ore-high`; ORE B176 RP1,
//!   1989, as reproduced e.g. in Claus and Schiehlen, Vehicle System Dynamics
//!   29 suppl., 1998): Ωc = 0.8246, Ωr = 0.0206, Ωs = 0.4380 rad/m, b = 0.75 m,
//!   alignment S(Ω) = A_a Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²)) (m²/(rad/m)),
//!   cross-level S(Ω) = (A_v / b²) Ωc² Ω² / ((Ω² + Ωr²)(Ω² + Ωc²)(Ω² + Ωs²))
//!   (rad²/(rad/m)); A_a = 2.119e-7 (low), 6.125e-7 (high), A_v = 4.032e-7,
//!   1.080e-6 m·rad. The high level's alignment agrees with the table GENSYS's
//!   manual prints (TRC_IPSD) to its five figures (a unit test); its
//!   cross-level and the low level were compared with no table.
//! * A table (a file): a header `wavenumber [UNIT], KIND [UNIT]…` (KIND
//!   alignment, cross_level or gauge; wavenumber in 1/m, rad/m, 1/ft or
//!   rad/ft, `1/…` meaning cycles; PSD in L^2/(WAVENUMBER UNIT) with L one of
//!   m, cm, mm, ft, in, or for cross-level rad^2 or mrad^2 (an angle) or L^2
//!   (the rails' difference in elevation, divided by 1.5 m squared)), then rows
//!   of numbers; interpolated linearly in log–log, zero outside its range.
//! * Measured geometry (a file): a header `distance [m|ft], KIND [UNIT]…`
//!   (alignment and gauge in m, cm, mm, ft or in; cross-level in rad, mrad or a
//!   length, the difference in elevation), rows at a uniform spacing, turned
//!   into a table by Welch's method: segments of 2^k samples (the largest with
//!   at least 8 segments, at most 4096 samples), Hann window, 50 % overlap, each
//!   segment's mean removed, the periodograms averaged and scaled to a
//!   one-sided density (Welch, IEEE Trans. Audio Electroacoustics 15, 1967).

use std::f64::consts::PI;
use std::path::Path;

use super::Kind;
use crate::Error;

/// Metres per foot.
pub const M_PER_FT: f64 = 0.3048;
/// The distance between the contact points of standard-gauge track (m): a
/// difference in elevation over it is the cross-level angle.
pub const CONTACT_SPACING_M: f64 = 1.5;

/// FRA class → (A_v, A_a in cm²·rad/m, Ωs, Ωc in rad/m) (Garg and Dukkipati, 1984).
pub const FRA: [(f64, f64, f64, f64); 6] = [
    (1.2107, 3.3634, 0.6046, 0.8245),
    (1.0181, 1.2107, 0.9308, 0.8245),
    (0.6816, 0.4128, 0.8520, 0.8245),
    (0.5376, 0.3027, 1.1312, 0.8245),
    (0.2095, 0.0762, 0.8209, 0.8245),
    (0.0339, 0.0339, 0.4380, 0.8245),
];

/// Per kind, its (Ω rad/ft, S) points.
type Tables = Vec<(Kind, Vec<(f64, f64)>)>;

#[derive(Clone, Debug, PartialEq)]
enum Source {
    Fra(usize),
    Ore {
        high: bool,
    },
    /// Per kind: (Ω rad/ft, S model units), Ω increasing, S > 0.
    Table(Vec<(Kind, Vec<(f64, f64)>)>),
}

/// A track's spectra, as `--track` names it.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    source: Source,
    /// How the command line said it.
    pub text: String,
    /// The spectra's own band, if any (a table's range), rad/ft.
    pub range: Option<(f64, f64)>,
}

impl Track {
    /// `fra1` … `fra6`, `ore-low`, `ore-high`, or a file (a PSD table or measured geometry).
    pub fn parse(text: &str) -> Result<Track, Error> {
        let t = text.trim().to_ascii_lowercase();
        let source = if let Some(c) = t
            .strip_prefix("fra-class-")
            .or_else(|| t.strip_prefix("fra"))
        {
            match c.parse::<usize>() {
                Ok(k @ 1..=6) => Source::Fra(k),
                _ => {
                    return Err(Error::new(format!(
                        "unknown FRA track class in --track `{text}` (expected fra1 … fra6)"
                    )));
                }
            }
        } else if t == "ore-low" || t == "erri-low" {
            Source::Ore { high: false }
        } else if t == "ore-high" || t == "erri-high" {
            Source::Ore { high: true }
        } else {
            let path = Path::new(text);
            let body = std::fs::read_to_string(path).map_err(|e| {
                Error::new(format!(
                    "--track `{text}`: not fra1 … fra6, ore-low, ore-high, and not a readable file ({e})"
                ))
            })?;
            return Track::from_text(&body, text);
        };
        Ok(Track {
            source,
            text: text.to_string(),
            range: None,
        })
    }

    /// A table or geometry file's contents, `name` for messages.
    pub fn from_text(body: &str, name: &str) -> Result<Track, Error> {
        let table = read_file(body, name)?;
        let range = table
            .iter()
            .map(|(_, p)| (p[0].0, p[p.len() - 1].0))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
        Ok(Track {
            source: Source::Table(table),
            text: name.to_string(),
            range,
        })
    }

    /// Whether the track has a spectrum of `kind`.
    pub fn has(&self, kind: Kind) -> bool {
        match &self.source {
            Source::Fra(_) | Source::Ore { .. } => kind != Kind::Gauge,
            Source::Table(t) => t.iter().any(|(k, _)| *k == kind),
        }
    }

    /// The one-sided PSD of `kind` at wavenumber `om` (rad/ft), model units.
    pub fn psd(&self, kind: Kind, om: f64) -> f64 {
        // rad/ft → rad/m; S per rad/m → per rad/ft: × (dΩ_m/dΩ_ft) = / 0.3048.
        let w = om / M_PER_FT;
        match &self.source {
            Source::Fra(c) => {
                let (av, aa, os, oc) = FRA[c - 1];
                let k = 0.25;
                let cm2 = 1e-4; // cm² → m²
                let s_m = match kind {
                    Kind::Alignment => k * aa * oc * oc / (w * w * (w * w + oc * oc)) * cm2,
                    Kind::CrossLevel => {
                        4.0 * k * av * oc * oc / ((w * w + oc * oc) * (w * w + os * os)) * cm2
                            / (CONTACT_SPACING_M * CONTACT_SPACING_M)
                    }
                    Kind::Gauge => 0.0,
                };
                per_rad_ft(kind, s_m)
            }
            Source::Ore { high } => {
                let (oc, or, os, b) = (0.8246, 0.0206, 0.4380, 0.75);
                let (aa, av) = if *high {
                    (6.125e-7, 1.080e-6)
                } else {
                    (2.119e-7, 4.032e-7)
                };
                let s_m = match kind {
                    Kind::Alignment => aa * oc * oc / ((w * w + or * or) * (w * w + oc * oc)),
                    Kind::CrossLevel => {
                        (av / (b * b)) * oc * oc * w * w
                            / ((w * w + or * or) * (w * w + oc * oc) * (w * w + os * os))
                    }
                    Kind::Gauge => 0.0,
                };
                per_rad_ft(kind, s_m)
            }
            Source::Table(t) => t
                .iter()
                .find(|(k, _)| *k == kind)
                .map_or(0.0, |(_, p)| interpolate(p, om)),
        }
    }
}

/// A PSD in SI (m²/(rad/m), or rad²/(rad/m)) in model units.
fn per_rad_ft(kind: Kind, s_m: f64) -> f64 {
    let len2 = if kind == Kind::CrossLevel {
        1.0
    } else {
        1.0 / (M_PER_FT * M_PER_FT)
    };
    s_m * len2 * M_PER_FT
}

fn interpolate(p: &[(f64, f64)], om: f64) -> f64 {
    if p.is_empty() || om < p[0].0 || om > p[p.len() - 1].0 {
        return 0.0;
    }
    let i = p.partition_point(|q| q.0 <= om).clamp(1, p.len() - 1);
    let ((x0, y0), (x1, y1)) = (p[i - 1], p[i]);
    if x1 == x0 {
        return y0;
    }
    let t = (om.ln() - x0.ln()) / (x1.ln() - x0.ln());
    (y0.ln() + t * (y1.ln() - y0.ln())).exp()
}

/// A length unit in ft.
fn length_ft(u: &str) -> Option<f64> {
    Some(match u {
        "m" => 1.0 / M_PER_FT,
        "cm" => 0.01 / M_PER_FT,
        "mm" => 0.001 / M_PER_FT,
        "ft" => 1.0,
        "in" => 1.0 / 12.0,
        _ => return None,
    })
}

/// A wavenumber unit's factor to rad/ft.
fn wavenumber_rad_ft(u: &str) -> Option<f64> {
    Some(match u {
        "rad/m" => M_PER_FT,
        "1/m" | "cycle/m" => 2.0 * PI * M_PER_FT,
        "rad/ft" => 1.0,
        "1/ft" | "cycle/ft" => 2.0 * PI,
        _ => return None,
    })
}

/// The factor from a value of `kind` in `u` to the model's unit (ft or rad).
fn value_factor(kind: Kind, u: &str) -> Option<f64> {
    if kind == Kind::CrossLevel {
        match u {
            "rad" => Some(1.0),
            "mrad" => Some(1e-3),
            _ => length_ft(u).map(|f| f / (CONTACT_SPACING_M / M_PER_FT)),
        }
    } else {
        length_ft(u)
    }
}

fn kind_of(name: &str) -> Option<Kind> {
    match name {
        "alignment" => Some(Kind::Alignment),
        "cross_level" | "cross-level" | "crosslevel" => Some(Kind::CrossLevel),
        "gauge" | "gage" => Some(Kind::Gauge),
        _ => None,
    }
}

/// `NAME [UNIT]`.
fn name_unit(field: &str) -> Option<(String, String)> {
    let f = field.trim();
    let open = f.find('[')?;
    let close = f.rfind(']')?;
    (close > open).then(|| {
        (
            f[..open].trim().to_ascii_lowercase(),
            f[open + 1..close].trim().replace(' ', ""),
        )
    })
}

fn split_fields(line: &str) -> Vec<&str> {
    if line.contains(',') {
        line.split(',').map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

fn read_file(body: &str, name: &str) -> Result<Tables, Error> {
    let mut lines = body
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hl, header)) = lines.next() else {
        return Err(Error::new(format!("{name}: empty track file")));
    };
    let heads: Vec<&str> = header.split(',').map(str::trim).collect();
    let cols: Vec<(String, String)> = heads
        .iter()
        .map(|h| {
            name_unit(h).ok_or_else(|| {
                Error::new(format!(
                    "{name}:{hl}: found header field `{h}`, expected NAME [UNIT] (e.g. `wavenumber [1/m], alignment [mm^2/(1/m)]`), fields separated by commas"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    if cols.len() < 2 {
        return Err(Error::new(format!(
            "{name}:{hl}: found {} column, expected wavenumber or distance and at least one of alignment, cross_level, gauge",
            cols.len()
        )));
    }
    let kinds: Vec<Kind> = cols[1..]
        .iter()
        .map(|(n, _)| {
            kind_of(n).ok_or_else(|| {
                Error::new(format!(
                    "{name}:{hl}: found column `{n}`, expected alignment, cross_level or gauge"
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (ln, l) in lines {
        let f = split_fields(l);
        if f.len() != cols.len() {
            return Err(Error::new(format!(
                "{name}:{ln}: found {} values, expected {} (as the header)",
                f.len(),
                cols.len()
            )));
        }
        let row: Vec<f64> = f
            .iter()
            .map(|x| {
                x.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        Error::new(format!(
                            "{name}:{ln}: found `{x}`, expected a finite number"
                        ))
                    })
            })
            .collect::<Result<_, _>>()?;
        rows.push(row);
    }
    match cols[0].0.as_str() {
        "wavenumber" => psd_table(name, &cols, &kinds, &rows),
        "distance" => geometry(name, &cols, &kinds, &rows),
        other => Err(Error::new(format!(
            "{name}:{hl}: found first column `{other}`, expected `wavenumber` (a PSD table) or `distance` (measured geometry)"
        ))),
    }
}

fn psd_table(
    name: &str,
    cols: &[(String, String)],
    kinds: &[Kind],
    rows: &[Vec<f64>],
) -> Result<Tables, Error> {
    let wu = &cols[0].1;
    let wf = wavenumber_rad_ft(wu).ok_or_else(|| {
        Error::new(format!(
            "{name}: found wavenumber unit `{wu}`, expected 1/m, rad/m, 1/ft or rad/ft"
        ))
    })?;
    let mut out = Vec::new();
    for (c, kind) in kinds.iter().enumerate() {
        let (cn, u) = &cols[c + 1];
        // L^2/(W): the value unit squared over a wavenumber unit.
        let bad = || {
            Error::new(format!(
                "{name}: found PSD unit `{u}` for `{cn}`, expected L^2/(W) with L a length (m, cm, mm, ft, in){} and W a wavenumber unit (1/m, rad/m, 1/ft, rad/ft)",
                if *kind == Kind::CrossLevel {
                    " or an angle (rad, mrad)"
                } else {
                    ""
                }
            ))
        };
        let (num, den) = u.split_once('/').ok_or_else(bad)?;
        let l = num.strip_suffix("^2").ok_or_else(bad)?;
        let den = den.trim_start_matches('(').trim_end_matches(')');
        let vf = value_factor(*kind, l).ok_or_else(bad)?;
        let df = wavenumber_rad_ft(den).ok_or_else(bad)?;
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for r in rows {
            let (w, s) = (r[0] * wf, r[c + 1] * vf * vf / df);
            if w <= 0.0 || s <= 0.0 {
                return Err(Error::new(format!(
                    "{name}: found wavenumber {} and PSD {} for `{cn}`, expected both positive (a log–log table)",
                    r[0],
                    r[c + 1]
                )));
            }
            if pts.last().is_some_and(|p| p.0 >= w) {
                return Err(Error::new(format!(
                    "{name}: wavenumber {} does not increase",
                    r[0]
                )));
            }
            pts.push((w, s));
        }
        if pts.len() < 2 {
            return Err(Error::new(format!(
                "{name}: found {} rows, expected at least 2",
                pts.len()
            )));
        }
        out.push((*kind, pts));
    }
    Ok(out)
}

fn geometry(
    name: &str,
    cols: &[(String, String)],
    kinds: &[Kind],
    rows: &[Vec<f64>],
) -> Result<Tables, Error> {
    let du = &cols[0].1;
    let df = length_ft(du).ok_or_else(|| {
        Error::new(format!(
            "{name}: found distance unit `{du}`, expected m, cm, mm, ft or in"
        ))
    })?;
    if rows.len() < 64 {
        return Err(Error::new(format!(
            "{name}: found {} samples, expected at least 64 for Welch's method",
            rows.len()
        )));
    }
    let dx = (rows[1][0] - rows[0][0]) * df;
    for w in rows.windows(2) {
        let d = (w[1][0] - w[0][0]) * df;
        if !(dx > 0.0 && (d - dx).abs() <= 1e-6 * dx) {
            return Err(Error::new(format!(
                "{name}: distance {} to {}: samples must be uniformly spaced and increasing ({} {du} apart as the first two)",
                w[0][0],
                w[1][0],
                rows[1][0] - rows[0][0]
            )));
        }
    }
    let mut out = Vec::new();
    for (c, kind) in kinds.iter().enumerate() {
        let (cn, u) = &cols[c + 1];
        let vf = value_factor(*kind, u).ok_or_else(|| {
            Error::new(format!(
                "{name}: found unit `{u}` for `{cn}`, expected a length (m, cm, mm, ft, in){}",
                if *kind == Kind::CrossLevel {
                    " or an angle (rad, mrad)"
                } else {
                    ""
                }
            ))
        })?;
        let x: Vec<f64> = rows.iter().map(|r| r[c + 1] * vf).collect();
        out.push((*kind, welch(&x, dx)));
    }
    Ok(out)
}

/// One-sided PSD (per rad/length) of samples `x` spaced `dx`, by Welch's
/// method (module docs): (Ω, S) for Ω > 0 up to the Nyquist wavenumber, zero
/// values dropped.
pub fn welch(x: &[f64], dx: f64) -> Vec<(f64, f64)> {
    let mut seg = 64;
    while seg * 2 <= 4096 && x.len() >= seg * 2 && (x.len() - seg * 2) / seg + 1 >= 8 {
        seg *= 2;
    }
    let step = seg / 2;
    let win: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos())
        .collect();
    let u: f64 = win.iter().map(|w| w * w).sum();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut count = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let s = &x[start..start + seg];
        let mean = s.iter().sum::<f64>() / seg as f64;
        let mut re: Vec<f64> = s.iter().zip(&win).map(|(v, w)| (v - mean) * w).collect();
        let mut im = vec![0.0; seg];
        fft(&mut re, &mut im);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += re[k] * re[k] + im[k] * im[k];
        }
        count += 1;
        start += step;
    }
    // Per cycle/length: |X|²·dx/U, doubled for one side (not at 0 and Nyquist);
    // per rad/length: / 2π.
    let dk = 2.0 * PI / (seg as f64 * dx);
    acc.iter()
        .enumerate()
        .skip(1)
        .map(|(k, a)| {
            let two = if k == seg / 2 { 1.0 } else { 2.0 };
            (k as f64 * dk, two * a / count as f64 * dx / u / (2.0 * PI))
        })
        .filter(|(_, s)| *s > 0.0)
        .collect()
}

/// In-place radix-2 FFT (length a power of two).
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (c, s) = ((ang * k as f64).cos(), (ang * k as f64).sin());
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len *= 2;
    }
}
