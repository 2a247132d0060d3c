//! appraise-gridworld (work in progress).
