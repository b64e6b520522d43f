//! Re-export of `brume::testing::loading`, plus `shared_or_skip!` in textual scope for
//! the test files that `#[macro_use]` it.
#![allow(unused_imports)]

pub use brume::shared_or_skip;
pub use brume::testing::loading::*;
