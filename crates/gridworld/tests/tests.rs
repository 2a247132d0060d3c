//! Integration tests of appraise-gridworld (one binary, several modules).

mod it;
