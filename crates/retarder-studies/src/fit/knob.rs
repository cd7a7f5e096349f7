//! A scenario parameter as a dial an optimiser turns: read and set on a checked scenario
//! through the parameter's own declaration, bounded by its declared range (or narrower).

use anyhow::{bail, Result};
use retarder_core::params::spec::{Bound, Kind};
use retarder_core::scenario::Scenario;

/// One numeric parameter of a fit or a design.
#[derive(Clone)]
pub struct Knob {
    /// The dotted key.
    pub key: String,
    /// Its unit (`-` for none).
    pub unit: &'static str,
    /// Smallest and largest value allowed.
    pub lo: f64,
    /// Largest value allowed.
    pub hi: f64,
    /// A whole number (e.g. the hole count).
    pub integer: bool,
    access: Access,
}

/// How the parameter is read and written.
#[derive(Clone, Copy)]
enum Access {
    Num(fn(&Scenario) -> Option<f64>, fn(&mut Scenario, f64)),
    Int(fn(&Scenario) -> i64, fn(&mut Scenario, i64)),
}

/// The value just inside an exclusive bound.
fn inside(x: f64, up: bool) -> f64 {
    let step = 1e-9 * x.abs().max(1e-9);
    if up {
        x - step
    } else {
        x + step
    }
}

fn bound(b: &Bound, sc: &Scenario, up: bool) -> f64 {
    match *b {
        Bound::None => {
            if up {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            }
        }
        Bound::Incl(x) => x,
        Bound::Excl(x) => inside(x, up),
        Bound::InclOf(f, _) => f(sc),
        Bound::ExclOf(f, _) => inside(f(sc), up),
    }
}

impl Knob {
    /// The knob of `key` in `sc`: a numeric or integer parameter.
    pub fn new(sc: &Scenario, key: &str) -> Result<Self> {
        let Some(p) = retarder_core::params::params().iter().find(|p| p.key == key) else {
            bail!("unknown key `{key}`; `retarder check FILE` lists every key with its unit");
        };
        if let Some(of) = p.alias_of {
            bail!("`{key}` is another spelling of `{of}`: give `{of}`");
        }
        match &p.kind {
            Kind::Num(n) => Ok(Self {
                key: key.into(),
                unit: p.unit,
                lo: bound(&n.range.lo, sc, false),
                hi: bound(&n.range.hi, sc, true),
                integer: false,
                access: Access::Num(n.get, n.set),
            }),
            Kind::Int(i) => Ok(Self {
                key: key.into(),
                unit: p.unit,
                lo: i.lo as f64,
                hi: (i.hi.0)(sc) as f64,
                integer: true,
                access: Access::Int(i.get, i.set),
            }),
            _ => bail!("`{key}` is not a number: only numeric parameters can be fitted or designed"),
        }
    }

    /// Narrows the bounds to `[lo, hi]` (within the declared range).
    pub fn bounded(mut self, lo: f64, hi: f64) -> Result<Self> {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            bail!("--bounds {}={lo}:{hi}: the lower bound is above the upper", self.key);
        }
        if lo < self.lo || hi > self.hi {
            bail!("--bounds {}={lo}:{hi}: outside the key's range [{}, {}]", self.key, self.lo, self.hi);
        }
        self.lo = lo;
        self.hi = hi;
        Ok(self)
    }

    /// The value in `sc`.
    pub fn get(&self, sc: &Scenario) -> f64 {
        match self.access {
            Access::Num(get, _) => get(sc).unwrap_or(f64::NAN),
            Access::Int(get, _) => get(sc) as f64,
        }
    }

    /// Sets the value (clamped to the bounds; rounded for an integer).
    pub fn set(&self, sc: &mut Scenario, v: f64) {
        let v = v.clamp(self.lo, self.hi);
        match self.access {
            Access::Num(_, set) => set(sc, v),
            Access::Int(_, set) => set(sc, v.round() as i64),
        }
    }
}
