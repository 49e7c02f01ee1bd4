//! Caps of a map's files, for [`toponav_core::fsutil::read_regular`]
//! (which also refuses what is not a regular file: a device such as
//! `/dev/zero` or a FIFO given as the YAML or the image fails at once
//! instead of being read for ever or blocking).

/// Cap of a map YAML file, bytes (1 MiB: map_server's YAML is a few lines).
pub const MAX_YAML_BYTES: u64 = 1 << 20;
/// Cap of a map image, bytes (512 MiB: a 20 000 x 20 000 PGM at 8 bits).
pub const MAX_IMAGE_BYTES: u64 = 512 << 20;
