//! Pictures: line charts (`plot`), episode GIFs (`animate`), episode and
//! detection pictures, REPORT.md's example episodes (`examples`), and the
//! layered renderer they draw with (`render`).

pub mod animate;
pub mod detection_picture;
pub mod examples;
pub mod picture;
pub mod plot;
pub mod render;
