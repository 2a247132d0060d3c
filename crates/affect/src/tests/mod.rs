//! Unit tests: the responses (table-driven, pure), the controller with a scripted evaluator, the
//! state tree, the configuration.

use crate::controller::EvaluationCache;
use crate::proposal::{AKS, CA, E, EP, SR, SRE, SRP, backtracking_name, propose};
use crate::record::*;
use crate::response::*;
use crate::test_utils::ScriptedEvaluator;
use crate::tree::*;
use crate::*;
use appraise_idiom::{Appraisals, IsoGaussian};
use appraise_svi::Evaluation;
use nalgebra::{SVector, Vector2};
use std::collections::BTreeMap;

/// The expected appraisals of the mechanisms evaluated so far in a decision, by name.
type Expected = BTreeMap<String, Appraisals>;

/// Expected appraisals `(P(z_Ac), P(z_d), P(z_p), P(z_i))`.
fn ap(ac: f64, d: f64, p: f64, i: f64) -> Appraisals {
    Appraisals {
        accumulated_constraints: ac,
        constraint: ac,
        desirability: d,
        progress: p,
        information_gain: i,
    }
}

fn expected(items: &[(&str, Appraisals)]) -> Expected {
    items.iter().map(|(n, a)| (n.to_string(), *a)).collect()
}

fn take(name: &str) -> Verdict {
    Verdict::Effectuate {
        mechanism: name.into(),
        fallback: false,
    }
}

fn fallback() -> Verdict {
    Verdict::Effectuate {
        mechanism: CA.into(),
        fallback: true,
    }
}

const SAFE: f64 = 1.0;
const RISKY: f64 = 0.5;

mod config;
mod controller;
mod downstream;
mod lazy;
mod responses;
mod tree;
