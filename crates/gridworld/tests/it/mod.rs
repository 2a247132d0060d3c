pub mod errors;
pub mod generator;
pub mod maps;
pub mod ray;
pub mod rosmap;
pub mod util;
pub mod world;
