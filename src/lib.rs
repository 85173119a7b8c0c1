
pub mod eigen;
