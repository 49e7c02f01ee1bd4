//! Pictures: line charts (`plot`), episode GIFs (`animate`), episode and
//! detection pictures, and the layered renderer they draw with (`render`).

pub mod animate;
pub mod detection_picture;
pub mod picture;
pub mod plot;
pub mod render;
