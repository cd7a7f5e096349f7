//! What a sweep runs: the varied keys and their values, their product or zip, and the
//! deterministic slice a shard takes.

use serde::{Deserialize, Serialize};

/// One `--vary`: a scenario key and the values it takes, as TOML value texts (`18000`,
/// `"circular"`, `0.25`), in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// The dotted key, e.g. `vehicle.mass_kg`.
    pub key: String,
    /// The values, as they go into `--set key=value`.
    pub values: Vec<String>,
}

/// Why a `--vary`, `--shard` or plan is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct PlanError(pub String);

/// Parses `key=start:stop:count` (count ≥ 1 values evenly spaced from start to stop, both
/// included) or `key=v1,v2,…` (the values as written).
pub fn parse_vary(arg: &str) -> Result<Vary, PlanError> {
    let err = |m: String| PlanError(format!("--vary {arg}: {m}"));
    let (key, rhs) = arg.split_once('=').ok_or_else(|| err("expected key=start:stop:count or key=v1,v2,…".into()))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(err("the key is empty".into()));
    }
    let keys = retarder_core::params::params();
    if !keys.iter().any(|p| p.key == key) {
        let near = keys
            .iter()
            .map(|p| (retarder_core::params::resolve::edit_distance(key, p.key), p.key))
            .min()
            .filter(|(d, _)| *d <= 3)
            .map_or(String::new(), |(_, k)| format!(" (did you mean `{k}`?)"));
        return Err(err(format!("unknown key `{key}`{near}; `retarder check FILE` lists every key with its unit")));
    }
    let parts: Vec<&str> = rhs.split(':').collect();
    let values = if parts.len() == 3 && parts.iter().all(|p| p.trim().parse::<f64>().is_ok()) {
        let num = |s: &str| s.trim().parse::<f64>().unwrap_or(f64::NAN);
        let (a, b) = (num(parts[0]), num(parts[1]));
        let count: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| err(format!("the count `{}` is not a whole number", parts[2].trim())))?;
        if count == 0 {
            return Err(err("the count must be at least 1".into()));
        }
        if !(a.is_finite() && b.is_finite()) {
            return Err(err("start and stop must be finite numbers".into()));
        }
        (0..count)
            .map(|k| if count == 1 { a } else { a + (b - a) * k as f64 / (count - 1) as f64 })
            .map(|v| format!("{v:?}"))
            .collect()
    } else {
        let values = split_top_level(rhs);
        if values.iter().any(|v| v.is_empty()) {
            return Err(err("an empty value in the list".into()));
        }
        values
    };
    Ok(Vary { key: key.to_string(), values })
}

/// Splits at commas outside brackets, braces and quotes.
fn split_top_level(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, false);
    for c in s.chars() {
        match c {
            '"' => quote = !quote,
            '[' | '{' if !quote => depth += 1,
            ']' | '}' if !quote => depth -= 1,
            ',' if !quote && depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

/// The runs of a sweep: point `i` gives each varied key one of its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The varied keys and their values.
    pub varies: Vec<Vary>,
    /// Zip (the k-th value of every key together) instead of the product.
    pub zip: bool,
}

impl Plan {
    /// A plan; a zip needs equally many values for every key, and no key twice.
    pub fn new(varies: Vec<Vary>, zip: bool) -> Result<Self, PlanError> {
        if varies.is_empty() {
            return Err(PlanError("give at least one --vary key=…".into()));
        }
        for (i, v) in varies.iter().enumerate() {
            if varies[..i].iter().any(|w| w.key == v.key) {
                return Err(PlanError(format!("--vary {}: the key is varied twice", v.key)));
            }
        }
        if zip && varies.iter().any(|v| v.values.len() != varies[0].values.len()) {
            let counts: Vec<String> = varies.iter().map(|v| format!("{}: {}", v.key, v.values.len())).collect();
            return Err(PlanError(format!("--zip needs as many values for every key ({})", counts.join(", "))));
        }
        Ok(Self { varies, zip })
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        if self.zip {
            self.varies[0].values.len()
        } else {
            self.varies.iter().map(|v| v.values.len()).product()
        }
    }

    /// Whether there are no runs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of run `i`, one per key (the product runs the last key fastest).
    pub fn point(&self, i: usize) -> Vec<&str> {
        if self.zip {
            return self.varies.iter().map(|v| v.values[i].as_str()).collect();
        }
        let mut rest = i;
        let mut out = vec![""; self.varies.len()];
        for (k, v) in self.varies.iter().enumerate().rev() {
            out[k] = v.values[rest % v.values.len()].as_str();
            rest /= v.values.len();
        }
        out
    }

    /// `--set key=value` texts of run `i`.
    pub fn sets(&self, i: usize) -> Vec<String> {
        self.varies.iter().zip(self.point(i)).map(|(v, x)| format!("{}={x}", v.key)).collect()
    }
}

/// `--shard K/N`: the K-th (1-based) of N slices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, 1…count.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(arg: &str) -> Result<Self, PlanError> {
        let err = |m: &str| PlanError(format!("--shard {arg}: {m}"));
        let (k, n) = arg.split_once('/').ok_or_else(|| err("expected K/N, e.g. 3/8"))?;
        let k: usize = k.trim().parse().map_err(|_| err("K is not a whole number"))?;
        let n: usize = n.trim().parse().map_err(|_| err("N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(err("expected 1 ≤ K ≤ N"));
        }
        Ok(Self { index: k, count: n })
    }

    /// The whole sweep as one slice.
    pub fn whole() -> Self {
        Self { index: 1, count: 1 }
    }

    /// The runs of this slice: every N-th run from the K-th (interleaved, so that slices of a
    /// sweep whose runs grow longer along a key take about equal time).
    pub fn runs(&self, total: usize) -> impl Iterator<Item = usize> + '_ {
        (self.index - 1..total).step_by(self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists() {
        let v = parse_vary("vehicle.mass_kg=10000:20000:3").unwrap();
        assert_eq!(v.values, ["10000.0", "15000.0", "20000.0"]);
        let v = parse_vary("valve.port_shape=circular,rectangular").unwrap();
        assert_eq!(v.values, ["circular", "rectangular"]);
        assert_eq!(parse_vary("vehicle.mass_kg=5:9:1").unwrap().values, ["5.0"]);
        for (bad, says) in [
            ("vehicle.mas_kg=1:2:3", "unknown key `vehicle.mas_kg` (did you mean `vehicle.mass_kg`?)"),
            ("vehicle.mass_kg=1:2:0", "the count must be at least 1"),
            ("vehicle.mass_kg=1:2:2.5", "not a whole number"),
            ("vehicle.mass_kg", "expected key="),
            ("vehicle.mass_kg=1,,2", "empty value"),
        ] {
            let e = parse_vary(bad).unwrap_err().to_string();
            assert!(e.contains(says) && e.contains("--vary"), "{bad}: {e}");
        }
    }

    /// The product runs the last key fastest; every point once.
    #[test]
    fn product_and_zip() {
        let a = Vary { key: "a".into(), values: vec!["1".into(), "2".into()] };
        let b = Vary { key: "b".into(), values: vec!["x".into(), "y".into(), "z".into()] };
        let p = Plan::new(vec![a.clone(), b.clone()], false).unwrap();
        assert_eq!(p.len(), 6);
        let pts: Vec<Vec<&str>> = (0..6).map(|i| p.point(i)).collect();
        assert_eq!(pts[0], ["1", "x"]);
        assert_eq!(pts[2], ["1", "z"]);
        assert_eq!(pts[3], ["2", "x"]);
        assert_eq!(p.sets(5), ["a=2", "b=z"]);
        assert!(Plan::new(vec![a.clone(), b.clone()], true).unwrap_err().0.contains("--zip"));
        let c = Vary { key: "c".into(), values: vec!["7".into(), "8".into()] };
        let z = Plan::new(vec![a.clone(), c], true).unwrap();
        assert_eq!((z.len(), z.point(1)), (2, vec!["2", "8"]));
        assert!(Plan::new(vec![a.clone(), a], false).unwrap_err().0.contains("twice"));
    }

    /// The shards of a sweep cover every run exactly once.
    #[test]
    fn shards_partition_the_runs() {
        let total = 23;
        let mut seen = vec![0; total];
        for k in 1..=4 {
            for i in (Shard { index: k, count: 4 }).runs(total) {
                seen[i] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
        for bad in ["5/4", "0/4", "1/0", "a/4", "3"] {
            assert!(Shard::parse(bad).unwrap_err().0.contains("--shard"), "{bad}");
        }
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    }
}
