//! A closed-loop run recorded column by column into one buffer: what the Python front hands to
//! numpy, each signal a contiguous row of one `(columns, samples)` array.
//!
//! Why one buffer and not a `Vec` per signal ([`LoopRecording`](crate::LoopRecording)'s way): a
//! run records some thirty signals. As thirty allocations of a few hundred KiB each, glibc's
//! allocator serves them from fresh pages and hands them back to the system when they are freed,
//! so that every run pays a page fault per 4 KiB it records (~0.35 ns per byte on the machine of
//! docs/benchmarks.md, as much as the loop's own cost per sample). One allocation of the whole
//! record is reused by the allocator from run to run far more often, and is written without being
//! zeroed first. Each value goes straight to its column: staging the samples row-major in the L1
//! cache and writing them out column by column was measured slower (docs/benchmarks.md).
//!
//! Layout: the columns of [`SIGNALS`], then the model's states ([`FrictionModel::state_label`]),
//! the controller's terms, then the caller's extra values; column `c`, sample `k` at
//! `c · rows + k`. The mode flags ([`FrictionModel::mode_flag`]) are a second buffer laid out the
//! same way.
use std::mem::MaybeUninit;

use frictionlab_core::control::{Measurement, Setpoint};
use frictionlab_core::friction::FrictionModel;

use crate::closed_loop::{LoopSample, LoopSink, Truth};
use crate::plant::Plant;

/// The signals every closed-loop record starts with, in its column order: the time, the plant's
/// motion, the force it felt and its friction, the setpoint, what the controller measured and what
/// it commanded.
pub const SIGNALS: [&str; 11] = [
    "t",
    "x",
    "v",
    "u",
    "friction",
    "x_ref",
    "v_ref",
    "a_ref",
    "x_measured",
    "v_measured",
    "u_command",
];

/// Where each group of columns starts, and how wide it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ColumnLayout {
    /// Samples recorded (every column's length).
    pub rows: usize,
    pub n_states: usize,
    pub n_modes: usize,
    pub n_terms: usize,
    pub n_extra: usize,
}

impl ColumnLayout {
    /// The first state column.
    pub fn states_at(&self) -> usize {
        SIGNALS.len()
    }
    /// The first term column.
    pub fn terms_at(&self) -> usize {
        self.states_at() + self.n_states
    }
    /// The first extra column.
    pub fn extra_at(&self) -> usize {
        self.terms_at() + self.n_terms
    }
    /// How many `f64` columns there are.
    pub fn width(&self) -> usize {
        self.extra_at() + self.n_extra
    }
}

/// A [`LoopSink`] writing every sample into one column-major buffer. `extra(state, measurement,
/// truth, setpoint, out)` fills the `n_extra` values of a sample (estimates, a Lyapunov function).
pub struct LoopColumns<X> {
    layout: ColumnLayout,
    /// Samples recorded so far (written out or staged).
    len: usize,
    /// Whether every sample had each group as wide as [`LoopSink::begin`] set it.
    complete: bool,
    /// Capacity `width · rows`, uninitialised until written; its length is set by
    /// [`LoopColumns::finish`] once every element has been written.
    data: Vec<f64>,
    flags: Vec<bool>,
    /// The extra values of the sample being recorded.
    stage: Vec<f64>,
    extra: X,
}

/// A finished record: the buffers and their layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub layout: ColumnLayout,
    /// `layout.width()` columns of `layout.rows` samples, one after the other.
    pub data: Vec<f64>,
    /// `layout.n_modes` columns of `layout.rows` flags.
    pub flags: Vec<bool>,
}

impl Columns {
    /// Column `c` (`0..layout.width()`).
    pub fn column(&self, c: usize) -> &[f64] {
        &self.data[c * self.layout.rows..(c + 1) * self.layout.rows]
    }
    /// The column of one of [`SIGNALS`] by name.
    pub fn signal(&self, name: &str) -> Option<&[f64]> {
        SIGNALS.iter().position(|&s| s == name).map(|c| self.column(c))
    }
    /// Mode flag `i` of every sample.
    pub fn flag(&self, i: usize) -> &[bool] {
        &self.flags[i * self.layout.rows..(i + 1) * self.layout.rows]
    }
}

impl<X> LoopColumns<X> {
    /// A sink with `n_extra` values per sample from `extra`.
    pub fn new(n_extra: usize, extra: X) -> Self {
        Self {
            layout: ColumnLayout {
                n_extra,
                ..ColumnLayout::default()
            },
            len: 0,
            complete: true,
            data: Vec::new(),
            flags: Vec::new(),
            stage: Vec::new(),
            extra,
        }
    }

    /// The record, if the run recorded every sample [`LoopSink::begin`] announced, each with every
    /// value (a run that stopped early has none).
    pub fn finish(mut self) -> Option<Columns> {
        let l = self.layout;
        if self.len != l.rows || !self.complete {
            return None;
        }
        // SAFETY: `record` has written element `c · rows + k` of `data` for every column c < width
        // and every sample k < len (each of the `width` chunks of `rows` it walks, as `complete`
        // vouches: every group as wide as announced), and likewise of `flags`, all within the
        // capacities `begin` reserved (the `spare_capacity_mut` slices are bounds-checked);
        // len == rows, so every element up to the new lengths is initialised.
        unsafe {
            self.data.set_len(l.width() * l.rows);
            self.flags.set_len(l.n_modes * l.rows);
        }
        Some(Columns {
            layout: l,
            data: self.data,
            flags: self.flags,
        })
    }
}

impl<F, S, X> LoopSink<F, S> for LoopColumns<X>
where
    F: FrictionModel,
    X: FnMut(&S, &Measurement, &Truth, &Setpoint, &mut [f64]),
{
    fn begin(&mut self, plant: &Plant<F>, rows: usize, n_terms: usize) {
        let m = plant.friction();
        let l = ColumnLayout {
            rows,
            n_states: m.states(),
            n_modes: m.modes(),
            n_terms,
            n_extra: self.layout.n_extra,
        };
        self.layout = l;
        self.len = 0;
        self.complete = true;
        self.data = Vec::with_capacity(l.width() * rows);
        self.flags = Vec::with_capacity(l.n_modes * rows);
        self.stage = vec![0.0; l.n_extra];
    }

    #[inline]
    fn record(&mut self, plant: &Plant<F>, s: &LoopSample<'_, F::Mode, S>) {
        let l = self.layout;
        let k = self.len;
        if k >= l.rows {
            // more samples than announced: `finish` returns None
            self.complete = false;
            return;
        }
        let (sp, m) = (s.setpoint, s.measurement);
        let (z, terms) = (s.plant.z(), s.terms);
        self.complete &= z.len() == l.n_states && terms.len() == l.n_terms && s.plant.modes.len() == l.n_modes;
        (self.extra)(s.controller, m, s.truth, sp, &mut self.stage[..l.n_extra]);
        let (rows, data) = (l.rows, self.data.spare_capacity_mut());
        let mut c = 0;
        let mut put = |v: f64| {
            data[c * rows + k] = MaybeUninit::new(v);
            c += 1;
        };
        for v in [
            s.t_s,
            s.plant.x(),
            s.plant.v(),
            s.u_n,
            s.friction_n,
            sp.x_m,
            sp.v_m_per_s,
            sp.a_m_per_s2,
            m.x_m,
            m.v_m_per_s,
            s.u_command_n,
        ] {
            put(v);
        }
        // (a group wider than announced is cut to it, and `complete` says the record is wrong)
        z.iter()
            .take(l.n_states)
            .chain(terms.iter().take(l.n_terms))
            .chain(&self.stage[..l.n_extra])
            .for_each(|&v| put(v));
        let g = plant.friction();
        let flags = self.flags.spare_capacity_mut();
        for (i, &mode) in s.plant.modes.iter().take(l.n_modes).enumerate() {
            flags[i * rows + k] = MaybeUninit::new(g.mode_flag(mode));
        }
        self.len += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::{run_closed_loop, run_closed_loop_into, LoopOptions};
    use crate::plant::PlantState;
    use crate::reference::Reference;
    use frictionlab_core::control::{Controller, Pid};

    /// The one buffer holds, column by column, exactly what [`run_closed_loop`]'s `Vec`s hold, for
    /// a run whose length is not a multiple of the stage and whose last sample is off the grid of
    /// `record_every`; a sink that stops early yields nothing.
    #[test]
    fn columns_hold_what_the_vecs_hold() {
        let plant = Plant::paper();
        let pid = Pid::paper_pd();
        let r = Reference::triangle(2e-3, 0.5, 0.1, 0.3).unwrap();
        let opts = LoopOptions {
            record_every: 3,
            ..LoopOptions::new(0.2017)
        };
        let rest = || PlantState::at_rest(plant.blocks());
        let extra = |_: &_, m: &Measurement, _: &Truth, sp: &Setpoint, out: &mut Vec<f64>| {
            out.extend([sp.x_m - m.x_m, 2.0 * m.v_m_per_s])
        };
        let vecs = run_closed_loop(&plant, rest(), &pid, pid.initial_state(), &r, &opts, extra, |_| true).unwrap();
        let mut sink = LoopColumns::new(
            2,
            |_: &_, m: &Measurement, _: &Truth, sp: &Setpoint, out: &mut [f64]| {
                out.copy_from_slice(&[sp.x_m - m.x_m, 2.0 * m.v_m_per_s])
            },
        );
        run_closed_loop_into(&plant, rest(), &pid, pid.initial_state(), &r, &opts, &mut sink, |_| {
            true
        })
        .unwrap();
        let cols = sink.finish().expect("complete");
        let (v, p) = (&vecs.recording, &vecs.recording.plant);
        let rows = p.t.len();
        assert_eq!(cols.layout.rows, rows);
        assert!(rows > 600, "{rows} rows");
        for (name, want) in [
            ("t", &p.t),
            ("x", &p.x),
            ("v", &p.v),
            ("u", &p.u),
            ("friction", &p.friction),
            ("x_ref", &v.x_ref),
            ("v_ref", &v.v_ref),
            ("a_ref", &v.a_ref),
            ("x_measured", &v.x_measured),
            ("v_measured", &v.v_measured),
            ("u_command", &v.u_command),
        ] {
            assert_eq!(cols.signal(name).unwrap(), &want[..], "{name}");
        }
        let l = cols.layout;
        let by_rows = |flat: &[f64], n: usize, i: usize| flat.iter().skip(i).step_by(n).copied().collect::<Vec<_>>();
        for i in 0..l.n_states {
            assert_eq!(cols.column(l.states_at() + i), &by_rows(&p.states, l.n_states, i)[..]);
        }
        for i in 0..l.n_terms {
            assert_eq!(cols.column(l.terms_at() + i), &by_rows(&v.terms, l.n_terms, i)[..]);
        }
        for i in 0..2 {
            assert_eq!(cols.column(l.extra_at() + i), &by_rows(&v.extra, 2, i)[..]);
        }
        for i in 0..l.n_modes {
            let want: Vec<bool> = p.flags.iter().skip(i).step_by(l.n_modes).copied().collect();
            assert_eq!(cols.flag(i), &want[..]);
        }
        assert!(
            p.flags.iter().any(|&f| f) && p.flags.iter().any(|&f| !f),
            "both modes recorded"
        );

        // stopped by the progress callback: no record
        let mut sink = LoopColumns::new(0, |_: &_, _: &_, _: &_, _: &_, _: &mut [f64]| {});
        assert!(
            run_closed_loop_into(&plant, rest(), &pid, pid.initial_state(), &r, &opts, &mut sink, |f| f
                < 0.5)
            .is_err()
        );
        assert!(sink.finish().is_none());
    }
}
