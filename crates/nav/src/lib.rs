//! appraise-nav (work in progress).
