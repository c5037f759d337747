//! Columns handed to Python: each a flat typed buffer (bytes, with its numpy
//! type code and shape) or a list of strings; the Python side wraps the
//! buffers with `numpy.frombuffer`, so no element passes through a Python
//! object. Per-member rows are the `gearsweep.MemberSummary` message the
//! sweep file holds, so a live sweep and a file read back give the same
//! columns under the same names.

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use gearsweep::output::schema::{MemberSummary, PointAttractorSet};

/// One column of a table.
pub enum Column {
    F64(Vec<f64>, Vec<usize>),
    U64(Vec<u64>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

impl Column {
    /// A 1-D f64 column.
    pub fn f64(values: Vec<f64>) -> Column {
        let n = values.len();
        Column::F64(values, vec![n])
    }

    /// Rows of unequal length as an (n, width) f64 block, NaN-padded.
    pub fn padded(rows: &[Vec<f64>]) -> Column {
        let width = rows.iter().map(Vec::len).max().unwrap_or(0);
        let mut data = vec![f64::NAN; rows.len() * width];
        for (i, row) in rows.iter().enumerate() {
            data[i * width..i * width + row.len()].copy_from_slice(row);
        }
        Column::F64(data, vec![rows.len(), width])
    }

    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let buffer = |code: &str, bytes: &[u8], shape: Vec<usize>| {
            (code.to_string(), PyBytes::new(py, bytes), shape)
                .into_pyobject(py)
                .map(|t| t.into_any())
        };
        match self {
            Column::F64(v, shape) => buffer("<f8", &to_bytes(v, f64::to_le_bytes), shape.clone()),
            Column::U64(v) => buffer("<u8", &to_bytes(v, u64::to_le_bytes), vec![v.len()]),
            Column::I64(v) => buffer("<i8", &to_bytes(v, i64::to_le_bytes), vec![v.len()]),
            Column::Bool(v) => {
                let bytes: Vec<u8> = v.iter().map(|&b| b as u8).collect();
                buffer("?", &bytes, vec![v.len()])
            }
            Column::Str(v) => Ok(PyList::new(py, v)?.into_any()),
        }
    }
}

fn to_bytes<T: Copy, const N: usize>(values: &[T], le: fn(T) -> [u8; N]) -> Vec<u8> {
    values.iter().flat_map(|&v| le(v)).collect()
}

/// Named columns in order.
#[derive(Default)]
pub struct Table(pub Vec<(String, Column)>);

impl Table {
    pub fn push(&mut self, name: &str, column: Column) {
        self.0.push((name.to_string(), column));
    }

    pub fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, column) in &self.0 {
            dict.set_item(name, column.to_py(py)?)?;
        }
        Ok(dict)
    }
}

/// One member as the file holds it: the summary, the Poincaré points and
/// the spectrum's amplitudes (f32 in the file).
pub struct MemberRow {
    pub summary: MemberSummary,
    pub poincare_q_um: Vec<f64>,
    pub poincare_rate_m_per_s: Vec<f64>,
    pub spectrum_um: Vec<f32>,
}

/// Every member row's fields as columns, in the order of `rows`.
pub fn member_table(rows: &[MemberRow]) -> Table {
    let mut t = Table::default();
    let f = |get: fn(&MemberSummary) -> f64| {
        Column::f64(rows.iter().map(|r| get(&r.summary)).collect())
    };
    let u = |get: fn(&MemberSummary) -> u64| {
        Column::U64(rows.iter().map(|r| get(&r.summary)).collect())
    };
    let b = |get: fn(&MemberSummary) -> bool| {
        Column::Bool(rows.iter().map(|r| get(&r.summary)).collect())
    };
    t.push("index", u(|m| m.index));
    t.push(
        "model",
        Column::Str(rows.iter().map(|r| r.summary.model.clone()).collect()),
    );
    t.push("speed_rpm", f(|m| m.speed_rpm));
    t.push("ra_um", f(|m| m.ra_um));
    t.push("dim", f(|m| m.dim));
    t.push(
        "axis_values",
        Column::padded(
            &rows
                .iter()
                .map(|r| r.summary.axis_values.clone())
                .collect::<Vec<_>>(),
        ),
    );
    t.push("start", u(|m| m.start as u64));
    t.push("branch", u(|m| m.branch as u64));
    t.push("start_r_offset_um", f(|m| m.start_r_offset_um));
    t.push("start_r_rate_offset", f(|m| m.start_r_rate_offset));
    t.push(
        "start_offsets",
        Column::padded(
            &rows
                .iter()
                .map(|r| r.summary.start_offsets.clone())
                .collect::<Vec<_>>(),
        ),
    );
    t.push("samples", u(|m| m.samples));
    t.push("surface_share", f(|m| m.surface_share));
    t.push("separation_share", f(|m| m.separation_share));
    t.push("back_share", f(|m| m.back_share));
    t.push("ldmf", f(|m| m.ldmf));
    t.push("dte_min_um", f(|m| m.dte_min_um));
    t.push("dte_max_um", f(|m| m.dte_max_um));
    t.push("dte_pp_um", f(|m| m.dte_pp_um));
    t.push("dte_rate_min_m_per_s", f(|m| m.dte_rate_min_m_per_s));
    t.push("dte_rate_max_m_per_s", f(|m| m.dte_rate_max_m_per_s));
    t.push("alpha_min_deg", f(|m| m.alpha_min_deg));
    t.push("alpha_max_deg", f(|m| m.alpha_max_deg));
    t.push("alpha_pp_deg", f(|m| m.alpha_pp_deg));
    t.push("poincare_distinct", u(|m| m.poincare_distinct as u64));
    t.push(
        "class",
        Column::Str(rows.iter().map(|r| r.summary.class.clone()).collect()),
    );
    t.push("period", u(|m| m.period as u64));
    t.push("class_code", u(|m| m.class_code as u64));
    t.push("lyapunov_computed", b(|m| m.lyapunov_computed));
    t.push("lyapunov_per_cycle", f(|m| m.lyapunov_per_cycle));
    t.push("lyapunov_per_second", f(|m| m.lyapunov_per_second));
    t.push("lyapunov_cycles", u(|m| m.lyapunov_cycles));
    t.push(
        "lyapunov_error_per_cycle",
        f(|m| m.lyapunov_error_per_cycle),
    );
    t.push(
        "lyapunov_error_per_second",
        f(|m| m.lyapunov_error_per_second),
    );
    t.push("lyapunov_blocks", u(|m| m.lyapunov_blocks));
    t.push("common_x_max_um", f(|m| m.common_x_max_um));
    t.push("common_y_max_um", f(|m| m.common_y_max_um));
    t.push("asymmetric", b(|m| m.asymmetric));
    t.push("spectrum_peak_order", f(|m| m.spectrum_peak_order));
    t.push("spectrum_peak_um", f(|m| m.spectrum_peak_um));
    t.push("diverged", b(|m| m.diverged));
    t.push("diverged_cycle", u(|m| m.diverged_cycle));
    t.push("steps_per_cycle", u(|m| m.steps_per_cycle as u64));
    t.push("recorded_cycles", u(|m| m.recorded_cycles as u64));
    t.push("x", f(|m| m.x));
    t.push(
        "poincare_q_um",
        Column::padded(
            &rows
                .iter()
                .map(|r| r.poincare_q_um.clone())
                .collect::<Vec<_>>(),
        ),
    );
    t.push(
        "poincare_rate_m_per_s",
        Column::padded(
            &rows
                .iter()
                .map(|r| r.poincare_rate_m_per_s.clone())
                .collect::<Vec<_>>(),
        ),
    );
    t.push(
        "spectrum_um",
        Column::padded(
            &rows
                .iter()
                .map(|r| r.spectrum_um.iter().map(|&a| a as f64).collect())
                .collect::<Vec<_>>(),
        ),
    );
    t
}

/// The `/sweep/attractors` messages as a list of dicts (the message's fields).
pub fn attractor_list<'py>(
    py: Python<'py>,
    points: &[PointAttractorSet],
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for p in points {
        let d = PyDict::new(py);
        d.set_item("model", &p.model)?;
        d.set_item("point", p.point)?;
        d.set_item("axis_values", p.axis_values.clone())?;
        d.set_item("branch", p.branch)?;
        d.set_item("starts", p.starts)?;
        d.set_item("classes", p.classes.clone())?;
        d.set_item("start_counts", p.start_counts.clone())?;
        d.set_item("first_members", p.first_members.clone())?;
        d.set_item("basin", p.basin.clone())?;
        list.append(d)?;
    }
    Ok(list)
}
