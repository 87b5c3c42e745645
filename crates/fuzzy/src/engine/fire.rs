//! Fuzzification, rule firing and the collection of each output's contributions.

use super::compiled::{CRule, Extra, Firing, Form, Op};
use super::scratch::Scratch;
use crate::defuzz::Contribution;
use crate::{Aggregation, Engine, FuzzyError, Implication, RangePolicy, SNorm, TNorm};

impl Engine {
    /// Fuzzifies the inputs and computes every rule's strength into `s.strengths`.
    pub(super) fn fire(
        &self,
        s: &mut Scratch,
        inputs: &[f64],
        firing: Firing,
    ) -> Result<(), FuzzyError> {
        self.fuzzify(s, inputs)?;
        if matches!(firing, Firing::Intuitionistic { .. }) && !self.extras.is_empty() {
            return Err(FuzzyError::InvalidParameter {
                name: "intuitionistic evaluation".into(),
                reason: "it takes no hedges but 'not', and no rule reading an output".into(),
            });
        }
        match firing {
            Firing::Standard => self.fire_standard(s),
            Firing::Intuitionistic { lambda } => self.fire_intuitionistic(s, lambda),
        }
        self.activate(s);
        Ok(())
    }

    /// Every input term's degree into `s.mu[..n]` and its complement into `s.mu[n..2n]`,
    /// after the arity, finiteness and range checks.
    fn fuzzify(&self, s: &mut Scratch, inputs: &[f64]) -> Result<(), FuzzyError> {
        if inputs.len() != self.inputs.len() {
            return Err(FuzzyError::Arity {
                what: "inputs",
                expected: self.inputs.len(),
                got: inputs.len(),
            });
        }
        for (i, (v, &x)) in self.inputs.iter().zip(inputs).enumerate() {
            s.inputs[i] = x;
            if !x.is_finite() {
                return Err(FuzzyError::NonFiniteInput {
                    variable: self.def.inputs[i].name.clone(),
                    value: x,
                });
            }
            let x = if x < v.min || x > v.max {
                match v.policy {
                    RangePolicy::Error => {
                        return Err(FuzzyError::InputOutOfRange {
                            variable: self.def.inputs[i].name.clone(),
                            value: x,
                            min: v.min,
                            max: v.max,
                        });
                    }
                    RangePolicy::Clamp => x.clamp(v.min, v.max),
                    RangePolicy::AsGiven => x,
                }
            } else {
                x
            };
            for (k, m) in v.shapes.iter().enumerate() {
                s.mu[v.offset + k] = m.degree(x);
            }
        }
        let n = self.n_mu;
        let (mu, neg) = s.mu.split_at_mut(n);
        for (d, m) in neg[..n].iter_mut().zip(mu.iter()) {
            *d = 1.0 - *m;
        }
        for (k, e) in self.extras.iter().enumerate() {
            if let Extra::Hedged { base, hedges } = e {
                let x = if *base == u32::MAX {
                    0.0
                } else {
                    s.mu[*base as usize]
                };
                s.mu[2 * n + k] = crate::Hedge::apply_all(hedges, x);
            }
        }
        Ok(())
    }

    /// Mamdani firing: each rule's antecedent under its block's operators, times its weight.
    fn fire_standard(&self, s: &mut Scratch) {
        let total = 2 * self.n_mu + self.extras.len();
        if !self
            .extras
            .iter()
            .any(|e| matches!(e, Extra::Output { .. }))
        {
            // No chained rule: the literals are all known before the first rule.
            let mu = &s.mu[..total];
            for (ri, r) in self.rules.iter().enumerate() {
                s.strengths[ri] = r.weight * self.strength(r, mu, &mut s.stack);
            }
            return;
        }
        for (ri, r) in self.rules.iter().enumerate() {
            if r.reads_outputs {
                self.read_outputs(s, ri);
            }
            s.strengths[ri] = r.weight * self.strength(r, &s.mu[..total], &mut s.stack);
        }
    }

    /// Rule `r`'s antecedent over the literals `mu` (inlined: it is the firing loop's body).
    #[inline(always)]
    fn strength(&self, r: &CRule, mu: &[f64], stack: &mut Vec<f64>) -> f64 {
        let (l0, l1) = (r.lits.0 as usize, r.lits.1 as usize);
        let lit = |k: usize| mu[self.lits[k] as usize];
        match r.form {
            Form::Single => lit(l0),
            Form::Min2 => {
                let (a, b) = (lit(l0), lit(l0 + 1));
                if b < a { b } else { a }
            }
            Form::Prod2 => lit(l0) * lit(l0 + 1),
            Form::Max2 => {
                let (a, b) = (lit(l0), lit(l0 + 1));
                if b > a { b } else { a }
            }
            Form::PSum2 => {
                let (a, b) = (lit(l0), lit(l0 + 1));
                a + b - a * b
            }
            Form::FlatAnd => {
                let and = self.blocks[r.block as usize].0;
                fold(&self.lits[l0..l1], mu, |a, b| and.apply(a, b))
            }
            Form::FlatOr => {
                let or = self.blocks[r.block as usize].1;
                fold(&self.lits[l0..l1], mu, |a, b| or.apply(a, b))
            }
            Form::General => {
                let (and, or) = self.blocks[r.block as usize];
                let ops = &self.ops[r.ops.0 as usize..r.ops.1 as usize];
                run_ops(ops, mu, stack, and, or)
            }
        }
    }

    /// Intuitionistic (vague) firing: non-membership by the Sugeno complement, AND as
    /// (min mu, max nu) and OR the reverse, the strength the midpoint of `[mu, 1 - nu]`.
    fn fire_intuitionistic(&self, s: &mut Scratch, lambda: f64) {
        let n = self.n_mu;
        for k in 0..n {
            let m = s.mu[k];
            let nu = (1.0 - m) / (1.0 + lambda * m);
            s.nu[k] = nu;
            // A negated proposition swaps membership and non-membership.
            s.mu[n + k] = nu;
            s.nu[n + k] = m;
        }
        for (ri, r) in self.rules.iter().enumerate() {
            let l0 = r.lits.0 as usize;
            let (m, nu) = match r.form {
                // Two propositions: intuitionistic AND is (min mu, max nu), OR the reverse,
                // whatever the block's operators.
                Form::Min2 | Form::Prod2 | Form::Max2 | Form::PSum2 => {
                    let (a, b) = (self.lits[l0] as usize, self.lits[l0 + 1] as usize);
                    let (ma, mb, na, nb) = (s.mu[a], s.mu[b], s.nu[a], s.nu[b]);
                    if matches!(r.form, Form::Min2 | Form::Prod2) {
                        (ma.min(mb), na.max(nb))
                    } else {
                        (ma.max(mb), na.min(nb))
                    }
                }
                Form::Single => {
                    let a = self.lits[l0] as usize;
                    (s.mu[a], s.nu[a])
                }
                Form::FlatAnd | Form::FlatOr | Form::General => {
                    let ops = &self.ops[r.ops.0 as usize..r.ops.1 as usize];
                    run_ops_ifs(ops, &s.mu, &s.nu, &mut s.stack, &mut s.stack_nu)
                }
            };
            // The midpoint of the vague interval [mu, 1 - nu].
            s.strengths[ri] = r.weight * (0.5 * (1.0 + m - nu)).clamp(0.0, 1.0);
        }
    }

    /// Collects output `oi`'s contributions into `s.contribs` (and per-term activations into
    /// `s.slots`).
    pub(super) fn collect(&self, s: &mut Scratch, oi: usize) {
        let o = &self.outputs[oi];
        s.contribs.clear();
        let nt = o.shape.shapes.len();
        match o.shape.aggregation {
            // The max over rules of a t-norm of each strength is the t-norm of the largest:
            // one slot per term and implication kind (clip, scale) suffices.
            Aggregation::Maximum if !o.listed => {
                let slots = &mut s.slots[..2 * nt];
                slots.fill(0.0);
                for &(ri, k) in &o.slots {
                    if !self.triggered(&s.triggered, ri) {
                        continue;
                    }
                    let w = s.strengths[ri as usize];
                    let k = k as usize;
                    if w > slots[k] {
                        slots[k] = w;
                    }
                }
                for (k, &w) in slots.iter().enumerate() {
                    if w > 0.0 {
                        s.contribs.push(Contribution {
                            term: k / 2,
                            w,
                            imp: if k % 2 == 0 {
                                Implication::Minimum
                            } else {
                                Implication::AlgebraicProduct
                            },
                        });
                    }
                }
            }
            _ => {
                for &ci in &o.cons {
                    let c = self.cons[ci as usize];
                    if !self.triggered(&s.triggered, c.rule) {
                        continue;
                    }
                    let w = self.cons_strength(&s.strengths, ci);
                    if w > 0.0 {
                        s.contribs.push(Contribution {
                            term: c.term as usize,
                            w,
                            imp: c.imp,
                        });
                    }
                }
            }
        }
    }

    /// The activation methods: which rules are triggered (fuzzylite's `First`, `Last`,
    /// `Highest`, `Lowest`, `Proportional` and `Threshold`; `General` triggers every rule).
    fn activate(&self, s: &mut Scratch) {
        use crate::Activation as A;
        if self.activations.is_empty() {
            // Every rule is triggered; `triggered` is not read (see `Engine::triggered`).
            return;
        }
        s.triggered[..self.rules.len()].fill(true);
        for &(method, r0, r1) in &self.activations {
            let (r0, r1) = (r0 as usize, r1 as usize);
            let strengths = &mut s.strengths[r0..r1];
            let triggered = &mut s.triggered[r0..r1];
            match method {
                A::General => {}
                A::First { rules, threshold } | A::Last { rules, threshold } => {
                    triggered.fill(false);
                    let mut n = 0;
                    let pass = |w: f64| w > 0.0 && w >= threshold;
                    let len = strengths.len();
                    let first = matches!(method, A::First { .. });
                    for i in 0..len {
                        let k = if first { i } else { len - 1 - i };
                        if n < rules && pass(strengths[k]) {
                            triggered[k] = true;
                            n += 1;
                        }
                    }
                }
                A::Highest { rules } | A::Lowest { rules } => {
                    triggered.fill(false);
                    s.ranked.clear();
                    s.ranked.extend(
                        strengths
                            .iter()
                            .enumerate()
                            .filter(|(_, w)| **w > 0.0)
                            .map(|(k, w)| (*w, k as u32)),
                    );
                    let highest = matches!(method, A::Highest { .. });
                    s.ranked.sort_by(|a, b| {
                        let by = if highest {
                            b.0.total_cmp(&a.0)
                        } else {
                            a.0.total_cmp(&b.0)
                        };
                        by.then(a.1.cmp(&b.1))
                    });
                    for &(_, k) in s.ranked.iter().take(rules as usize) {
                        triggered[k as usize] = true;
                    }
                }
                A::Proportional => {
                    let sum: f64 = strengths.iter().filter(|w| **w > 0.0).sum();
                    for (w, t) in strengths.iter_mut().zip(triggered.iter_mut()) {
                        *t = *w > 0.0;
                        if *t {
                            *w /= sum;
                        }
                    }
                }
                A::Threshold {
                    comparator,
                    threshold,
                } => {
                    for (w, t) in strengths.iter().zip(triggered.iter_mut()) {
                        *t = comparator.holds(*w, threshold);
                    }
                }
            }
        }
    }

    /// The output literals before rule `ri`: each read term's activation from the rules fired
    /// before it (aggregated as its output aggregates; 0 if none concluded on it), hedged.
    fn read_outputs(&self, s: &mut Scratch, ri: usize) {
        let n = self.n_mu;
        for (k, e) in self.extras.iter().enumerate() {
            let Extra::Output {
                output,
                term,
                hedges,
            } = e
            else {
                continue;
            };
            let o = &self.outputs[*output as usize];
            let mut act: Option<f64> = None;
            for &ci in &o.cons {
                let c = &self.cons[ci as usize];
                if c.rule as usize >= ri {
                    break;
                }
                if c.term == *term {
                    let w = self.cons_strength(&s.strengths, ci);
                    act = Some(act.map_or(w, |a| o.shape.aggregation.combine(a, w)));
                }
            }
            s.mu[2 * n + k] = crate::Hedge::apply_all(hedges, act.unwrap_or(0.0));
        }
    }

    /// Whether rule `r` is triggered: always under General activation (the flags are then
    /// neither set nor read, so a hot path pays nothing for the other methods).
    #[inline]
    pub(super) fn triggered(&self, flags: &[bool], r: u32) -> bool {
        self.activations.is_empty() || flags[r as usize]
    }

    /// The activation consequent `ci` receives: its rule's, under its hedges.
    #[inline]
    pub(super) fn cons_strength(&self, strengths: &[f64], ci: u32) -> f64 {
        let c = &self.cons[ci as usize];
        let w = strengths[c.rule as usize];
        let (h0, h1) = (c.hedges.0 as usize, c.hedges.1 as usize);
        if h0 == h1 {
            w
        } else {
            crate::Hedge::apply_all(&self.chains[h0..h1], w)
        }
    }
}

#[inline]
fn fold(lits: &[u32], mu: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    let mut acc = mu[lits[0] as usize];
    for &i in &lits[1..] {
        acc = f(acc, mu[i as usize]);
    }
    acc
}

fn run_ops(ops: &[Op], mu: &[f64], stack: &mut Vec<f64>, and: TNorm, or: SNorm) -> f64 {
    stack.clear();
    for op in ops {
        match *op {
            Op::Lit(i) => stack.push(mu[i as usize]),
            Op::And(n) | Op::Or(n) => {
                let at = stack.len() - n as usize;
                let mut acc = stack[at];
                for &v in &stack[at + 1..] {
                    acc = if matches!(op, Op::And(_)) {
                        and.apply(acc, v)
                    } else {
                        or.apply(acc, v)
                    };
                }
                stack.truncate(at);
                stack.push(acc);
            }
        }
    }
    stack.pop().unwrap_or(0.0)
}

fn run_ops_ifs(
    ops: &[Op],
    mu: &[f64],
    nu: &[f64],
    sm: &mut Vec<f64>,
    sn: &mut Vec<f64>,
) -> (f64, f64) {
    sm.clear();
    sn.clear();
    for op in ops {
        match *op {
            Op::Lit(i) => {
                sm.push(mu[i as usize]);
                sn.push(nu[i as usize]);
            }
            Op::And(n) | Op::Or(n) => {
                let at = sm.len() - n as usize;
                let (mut am, mut an) = (sm[at], sn[at]);
                for k in at + 1..sm.len() {
                    if matches!(op, Op::And(_)) {
                        am = am.min(sm[k]);
                        an = an.max(sn[k]);
                    } else {
                        am = am.max(sm[k]);
                        an = an.min(sn[k]);
                    }
                }
                sm.truncate(at);
                sn.truncate(at);
                sm.push(am);
                sn.push(an);
            }
        }
    }
    (sm.pop().unwrap_or(0.0), sn.pop().unwrap_or(1.0))
}
