//! MATLAB/Octave `.m` files of linear models: the matrices and an `ss` object with names.

use retarder_core::linear::StateSpace;
use std::fmt::Write;

fn matrix(name: &str, rows: &[Vec<f64>], ncols: usize) -> String {
    let mut s = format!("{name} = [");
    if rows.is_empty() || ncols == 0 {
        let _ = write!(s, "zeros({}, {})", rows.len(), ncols);
    } else {
        for (i, r) in rows.iter().enumerate() {
            if i > 0 {
                s.push_str("; ");
            }
            let vals: Vec<String> = r.iter().map(|v| format!("{v:e}")).collect();
            s.push_str(&vals.join(" "));
        }
    }
    s.push_str("];\n");
    s
}

fn names(list: &[retarder_core::linear::state_space::Named]) -> String {
    let v: Vec<String> = list.iter().map(|n| format!("'{} [{}]'", n.name, n.unit)).collect();
    format!("{{{}}}", v.join(", "))
}

/// The `.m` text for one model, its variables suffixed with `suffix` (e.g. `_1`).
pub fn ss_script(title: &str, suffix: &str, m: &StateSpace) -> String {
    let (nx, nu, nd, ny) = (m.states.len(), m.inputs.len(), m.disturbances.len(), m.outputs.len());
    let mut s = String::new();
    let _ = writeln!(s, "% {title}");
    for (k, v) in &m.operating_point {
        let _ = writeln!(s, "%   operating point: {k} = {v}");
    }
    s.push_str(&matrix(&format!("A{suffix}"), &m.a, nx));
    s.push_str(&matrix(&format!("B{suffix}"), &m.b, nu));
    s.push_str(&matrix(&format!("E{suffix}"), &m.e, nd));
    s.push_str(&matrix(&format!("C{suffix}"), &m.c, nx));
    s.push_str(&matrix(&format!("D{suffix}"), &m.d, nu));
    let inputs: Vec<_> = m.inputs.iter().chain(&m.disturbances).cloned().collect();
    let _ = writeln!(
        s,
        "sys{suffix} = ss(A{suffix}, [B{suffix} E{suffix}], C{suffix}, [D{suffix} zeros({ny}, {nd})], 'StateName', {}, 'InputName', {}, 'OutputName', {});",
        names(&m.states),
        names(&inputs),
        names(&m.outputs)
    );
    s
}
