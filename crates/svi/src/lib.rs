//! appraise-svi (work in progress).
