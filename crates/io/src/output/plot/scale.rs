//! The scale of an axis: "nice" tick steps and values, tick labels with the digits the step
//! needs, the axis title with its unit and SI prefix ([`AxisTicks`]), and the plotters
//! coordinate that puts the grid lines at those ticks ([`Ticked`]).

use super::Axis;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

/// A tick step for `span` with about `target` intervals: 1, 2 or 5 × 10^k. A span that is not
/// positive and finite gives 1.
pub fn nice_step(span: f64, target: usize) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / target.max(1) as f64;
    let exp = raw.log10().floor() as i32;
    let norm = raw / times_ten_to(1.0, exp);
    let m = if norm <= 1.0 {
        1.0
    } else if norm <= 2.0 {
        2.0
    } else if norm <= 5.0 {
        5.0
    } else {
        10.0
    };
    times_ten_to(m, exp)
}

/// m × 10^exp, rounded once (so 5 × 10⁻³ is the double nearest 0.005).
fn times_ten_to(m: f64, exp: i32) -> f64 {
    if exp >= 0 {
        m * 10f64.powi(exp)
    } else {
        m / 10f64.powi(-exp)
    }
}

/// The tick values k × `step` inside [`lo`, `hi`] (exact 0 included when in range).
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last.min(first + 1000))
        .map(|k| k as f64 * step)
        .collect()
}

/// `v` with `digits` significant digits, trailing zeros dropped: `0.667`, `12.3`, `1.5e-6`
/// (scientific below 10⁻³ and from 10⁵ on).
pub fn format_sig(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 {
            "0".to_string()
        } else {
            format!("{v}")
        };
    }
    let digits = digits.max(1);
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let decimals = (digits as i32 - 1 - e).max(0) as usize;
        trim_zeros(format!("{v:.decimals$}"))
    } else {
        let s = format!("{:.*e}", digits - 1, v);
        match s.split_once('e') {
            Some((m, exp)) => format!("{}e{exp}", trim_zeros(m.to_string())),
            None => s,
        }
    }
}

/// Drops trailing zeros after a decimal point (and the point itself if nothing is left).
fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The SI prefixes by power of ten.
const PREFIXES: [(i32, &str); 9] = [
    (-12, "p"),
    (-9, "n"),
    (-6, "µ"),
    (-3, "m"),
    (0, ""),
    (3, "k"),
    (6, "M"),
    (9, "G"),
    (12, "T"),
];

/// `n` in superscript digits: `⁻⁶`.
pub fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `s` with a leading hyphen-minus written as the minus sign `−`.
fn minus(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) => format!("−{rest}"),
        None => s,
    }
}

/// The ticks of one axis and how they are written: the values, their labels and the axis
/// title with its unit. A label is `(v − offset) / 10^exp` with the decimals the step needs;
/// the offset (when the values share more leading digits than a label can show, like a
/// radius of 1.000004 mm) and the power (an SI prefix, or `10ⁿ` in the unit) are in the title:
/// `R − 1 mm (nm)`.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisTicks {
    /// The tick values, in the data's units.
    pub values: Vec<f64>,
    /// The tick labels.
    pub labels: Vec<String>,
    /// The axis title, e.g. `y (mm)`.
    pub title: String,
    offset: f64,
    exp: i32,
    decimals: usize,
}

impl AxisTicks {
    /// About `target` ticks in [`lo`, `hi`] for `axis`.
    pub fn new(lo: f64, hi: f64, target: usize, axis: &Axis) -> Self {
        let step = nice_step(hi - lo, target);
        let values = ticks(lo, hi, step);
        let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // A label shows at most 4 significant digits; past that, take a round offset out.
        let digits = |m: f64| (m.log10().floor() - step.log10().floor()) as i32 + 1;
        let offset = if largest > 0.0 && digits(largest) > 4 {
            let q = 10f64.powf(((hi - lo).abs().max(step)).log10().ceil());
            (0.5 * (lo + hi) / q).round() * q
        } else {
            0.0
        };
        let spread = values
            .iter()
            .fold(0.0f64, |m, v| m.max((v - offset).abs()))
            .max(step);
        let magnitude = spread.log10().floor() as i32;
        let exp = if axis.si_prefix {
            (magnitude.div_euclid(3) * 3).clamp(-12, 12)
        } else if step >= 1e-4 && spread < 1e6 {
            0
        } else {
            magnitude
        };
        let decimals = (f64::from(exp) - step.log10() - 1e-9).ceil().max(0.0) as usize;
        let mut t = AxisTicks {
            values,
            labels: Vec::new(),
            title: String::new(),
            offset,
            exp,
            decimals,
        };
        t.labels = t.values.iter().map(|&v| t.label(v)).collect();
        t.title = t.title_of(axis, step);
        t
    }

    /// The coordinate of an axis from `lo` to `hi` with these ticks (and no other grid lines).
    pub fn coord(&self, lo: f64, hi: f64) -> Ticked {
        Ticked {
            lo,
            hi,
            ticks: self.values.clone(),
            log: false,
        }
    }

    /// The label of value `v`.
    pub fn label(&self, v: f64) -> String {
        let m = (v - self.offset) / 10f64.powi(self.exp);
        let decimals = self.decimals;
        let s = format!("{m:.decimals$}");
        // Rounding can leave "-0.0" for a value that is zero at this precision.
        if s.trim_start_matches('-')
            .bytes()
            .all(|b| b == b'0' || b == b'.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            minus(s)
        }
    }

    fn title_of(&self, axis: &Axis, step: f64) -> String {
        let unit = if axis.si_prefix {
            let prefix = PREFIXES
                .iter()
                .find(|(e, _)| *e == self.exp)
                .map_or("", |p| p.1);
            format!("{prefix}{}", axis.unit)
        } else if self.exp != 0 {
            format!("10{} {}", superscript(self.exp), axis.unit)
                .trim_end()
                .to_string()
        } else {
            axis.unit.clone()
        };
        let name = if self.offset == 0.0 {
            axis.name.clone()
        } else {
            format!("{} − {}", axis.name, self.offset_text(axis, step))
        };
        if unit.is_empty() {
            name
        } else {
            format!("{name} ({unit})")
        }
    }

    /// The offset with its unit, to the digits that distinguish it at this step: `1 mm`.
    fn offset_text(&self, axis: &Axis, step: f64) -> String {
        let o = self.offset;
        let digits = ((o.abs().log10().floor() - step.log10().floor()) as i32 + 1).clamp(1, 15);
        let (value, unit) = if axis.si_prefix {
            let e = ((o.abs().log10().floor() as i32).div_euclid(3) * 3).clamp(-12, 12);
            let prefix = PREFIXES.iter().find(|(p, _)| *p == e).map_or("", |p| p.1);
            (o / 10f64.powi(e), format!("{prefix}{}", axis.unit))
        } else {
            (o, axis.unit.clone())
        };
        let text = minus(format_sig(value, digits as usize));
        if unit.is_empty() {
            text
        } else {
            format!("{text} {unit}")
        }
    }
}

/// A plotters axis from `lo` to `hi` whose grid lines and labels are at `ticks` (those of an
/// [`AxisTicks`]), mapped like plotters' own `f64` axis, linearly or (for [`Ticked::log`])
/// by the logarithm.
#[derive(Clone, Debug, PartialEq)]
pub struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    log: bool,
}

impl Ticked {
    /// A logarithmic axis from `lo` to `hi` (both positive) with grid lines at `ticks`; values
    /// that are not positive map below the axis.
    pub fn log(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        Ticked {
            lo,
            hi,
            ticks,
            log: true,
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        if self.hi == self.lo {
            return (limit.0 + limit.1) / 2;
        }
        let f = if self.log {
            (v.max(1e-300).log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        let length = f64::from(limit.1 - limit.0);
        if !f.is_finite() {
            return if f > 0.0 { limit.1 } else { limit.0 };
        }
        let d = if length >= 0.0 {
            (length * f + 1e-3).floor()
        } else {
            (length * f - 1e-3).ceil()
        };
        limit.0 + d.clamp(-1e9, 1e9) as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}
