//! Loading labelled images: the simulated dataset written by
//! `toponav dataset` ([`load_sim_dataset`]) and COCO detection files
//! ([`load_coco`]), plus resampling to the detector's input size
//! ([`resize_to`]).
//!
//! Everything read from a file is checked (schema, image sizes, boxes
//! inside the image, finite numbers); an error names the file and the field
//! at fault (`labels.json: images[3].boxes[0].bbox: ...`).

mod coco;
mod json;
mod resize;

pub use coco::load_coco;
pub use resize::resize_to;

use std::io::Cursor;
use std::path::{Component, Path};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::sample::{GtBox, LabeledImage};
use crate::error::LearnError;
use json::{arr, bad, get, num, read_json, string, uint};

/// The largest accepted image side, pixels: larger headers are refused
/// before anything is allocated for them.
pub const MAX_IMAGE_SIDE: u32 = 4096;

/// The smallest box the detector is required to find.
///
/// Like KITTI's minimum height, boxes narrower or lower than this (tiny far
/// landmarks, slivers at the image border or behind an occluder) are kept
/// but marked `ignore`: neither a hit nor a miss in the evaluation, and
/// neither a positive nor a negative in training.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MinBox {
    /// Minimum box width, pixels.
    pub min_width_px: f32,
    /// Minimum box height, pixels.
    pub min_height_px: f32,
}

impl Default for MinBox {
    /// 4 px wide and 8 px high.
    fn default() -> Self {
        MinBox {
            min_width_px: 4.0,
            min_height_px: 8.0,
        }
    }
}

impl MinBox {
    /// Checks that both sizes are finite and non-negative.
    pub fn validate(&self) -> Result<(), LearnError> {
        for (field, v) in [
            ("min_box.min_width_px", self.min_width_px),
            ("min_box.min_height_px", self.min_height_px),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(LearnError::Config {
                    field: field.into(),
                    message: format!("must be a finite number >= 0, found {v}"),
                });
            }
        }
        Ok(())
    }

    /// Whether a `[x0, y0, x1, y1]` box (pixels) is below the minimum size.
    pub fn is_small(&self, bbox: &[f32; 4]) -> bool {
        bbox[2] - bbox[0] < self.min_width_px || bbox[3] - bbox[1] < self.min_height_px
    }
}

/// Reads a dataset directory written by `toponav dataset`: `labels.json`
/// (schema 1) and the PNG images it lists, in the order listed.
///
/// Boxes are `[x0, y0, x1, y1]` pixels with x1/y1 exclusive; boxes smaller
/// than `min_box` get `ignore = true`. Each image keeps its world seed.
pub fn load_sim_dataset(dir: &Path, min_box: MinBox) -> Result<Vec<LabeledImage>, LearnError> {
    min_box.validate()?;
    let path = dir.join("labels.json");
    let file = path.display().to_string();
    let root = read_json(&path)?;
    let schema = uint(get(&root, "schema", &file, "")?, &file, "schema", u64::MAX)?;
    if schema != 1 {
        return Err(bad(&file, "schema", format!("expected 1, found {schema}")));
    }
    let width = side(get(&root, "width", &file, "")?, &file, "width")?;
    let height = side(get(&root, "height", &file, "")?, &file, "height")?;
    let entries = arr(get(&root, "images", &file, "")?, &file, "images")?;
    let mut out = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let at = format!("images[{i}]");
        let rel = string(get(e, "file", &file, &at)?, &file, &format!("{at}.file"))?;
        let rel = relative_path(rel, &file, &format!("{at}.file"))?;
        let world_seed = uint(
            get(e, "world_seed", &file, &at)?,
            &file,
            &format!("{at}.world_seed"),
            u64::MAX,
        )?;
        let list = arr(get(e, "boxes", &file, &at)?, &file, &format!("{at}.boxes"))?;
        let mut boxes = Vec::with_capacity(list.len());
        for (j, b) in list.iter().enumerate() {
            let bat = format!("{at}.boxes[{j}]");
            boxes.push(sim_box(b, &file, &bat, width, height, min_box)?);
        }
        let png_path = dir.join(rel);
        let (w, h, rgb) = read_png(&png_path)?;
        if (w, h) != (width, height) {
            return Err(bad(
                &file,
                format!("{at}.file"),
                format!(
                    "{} is {w}x{h} pixels, the header says {width}x{height}",
                    png_path.display()
                ),
            ));
        }
        out.push(LabeledImage {
            source: png_path.display().to_string(),
            width,
            height,
            rgb,
            boxes,
            world_seed: Some(world_seed),
        });
    }
    Ok(out)
}

/// One entry of `images[i].boxes`.
fn sim_box(
    b: &Value,
    file: &str,
    at: &str,
    width: u32,
    height: u32,
    min_box: MinBox,
) -> Result<GtBox, LearnError> {
    let field = format!("{at}.bbox");
    let coords = arr(get(b, "bbox", file, at)?, file, &field)?;
    if coords.len() != 4 {
        return Err(bad(
            file,
            &field,
            format!("expected [x0, y0, x1, y1], found {} numbers", coords.len()),
        ));
    }
    let mut bbox = [0f32; 4];
    for (k, v) in coords.iter().enumerate() {
        bbox[k] = num(v, file, &format!("{field}[{k}]"))? as f32;
    }
    let [x0, y0, x1, y1] = bbox;
    if !(0.0 <= x0 && x0 < x1 && x1 <= width as f32 && 0.0 <= y0 && y0 < y1 && y1 <= height as f32)
    {
        return Err(bad(
            file,
            &field,
            format!(
                "[{x0}, {y0}, {x1}, {y1}] is not a non-empty box inside the \
                 {width}x{height} image (need 0 <= x0 < x1 <= width, 0 <= y0 < y1 <= height)"
            ),
        ));
    }
    let class = string(get(b, "class", file, at)?, file, &format!("{at}.class"))?.to_string();
    let instance_id = match b.get("instance_id") {
        None | Some(Value::Null) => None,
        Some(v) => Some(uint(v, file, &format!("{at}.instance_id"), u32::MAX as u64)? as u32),
    };
    for key in ["range", "bearing"] {
        if let Some(v) = b.get(key) {
            num(v, file, &format!("{at}.{key}"))?;
        }
    }
    Ok(GtBox {
        bbox,
        class,
        instance_id,
        ignore: min_box.is_small(&bbox),
    })
}

/// An image side from a JSON header: an integer in `1..=MAX_IMAGE_SIDE`.
fn side(v: &Value, file: &str, field: &str) -> Result<u32, LearnError> {
    let s = uint(v, file, field, MAX_IMAGE_SIDE as u64)?;
    if s == 0 {
        return Err(bad(file, field, "must be at least 1 pixel"));
    }
    Ok(s as u32)
}

/// Refuses absolute paths and `..`: images lie inside the dataset directory.
fn relative_path<'a>(rel: &'a str, file: &str, field: &str) -> Result<&'a Path, LearnError> {
    let p = Path::new(rel);
    let ok = !rel.is_empty()
        && p.components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    if ok {
        Ok(p)
    } else {
        Err(bad(
            file,
            field,
            format!("{rel:?} must be a relative path inside the image directory"),
        ))
    }
}

/// Byte cap of an image file of a dataset: 256 MiB.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// Decodes a PNG file to `(width, height, rgb)`: 8-bit RGB, row-major.
/// Gray, gray+alpha, palette and 16-bit images are converted; alpha is
/// dropped. Sides above [`MAX_IMAGE_SIDE`] are refused before decoding.
pub fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>), LearnError> {
    let file = path.display().to_string();
    let bytes = toponav_core::fsutil::read_regular(path, MAX_IMAGE_FILE_BYTES).map_err(|e| {
        LearnError::Io {
            path: file.clone(),
            message: e.to_string(),
        }
    })?;
    decode_png(&bytes, &file)
}

/// Reads a PNG or JPEG file (told apart by their magic bytes) as 8-bit RGB.
pub fn read_image(path: &Path) -> Result<(u32, u32, Vec<u8>), LearnError> {
    let file = path.display().to_string();
    let bytes = toponav_core::fsutil::read_regular(path, MAX_IMAGE_FILE_BYTES).map_err(|e| {
        LearnError::Io {
            path: file.clone(),
            message: e.to_string(),
        }
    })?;
    if bytes.starts_with(&[0xFF, 0xD8]) {
        decode_jpeg(&bytes, &file)
    } else {
        decode_png(&bytes, &file)
    }
}

/// A JPEG as 8-bit RGB; sizes are checked before the pixels are decoded.
pub fn decode_jpeg(bytes: &[u8], file: &str) -> Result<(u32, u32, Vec<u8>), LearnError> {
    use jpeg_decoder::PixelFormat;
    let mut dec = jpeg_decoder::Decoder::new(Cursor::new(bytes));
    dec.read_info()
        .map_err(|e| bad(file, "jpeg", e.to_string()))?;
    let info = dec
        .info()
        .ok_or_else(|| bad(file, "jpeg", "no image header".to_string()))?;
    let (w, h) = (info.width as u32, info.height as u32);
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(bad(
            file,
            "jpeg",
            format!("{w}x{h} pixels: each side must be 1..={MAX_IMAGE_SIDE}"),
        ));
    }
    let px = dec.decode().map_err(|e| bad(file, "jpeg", e.to_string()))?;
    let n = w as usize * h as usize;
    let rgb: Vec<u8> = match info.pixel_format {
        PixelFormat::RGB24 => px,
        PixelFormat::L8 => px.iter().flat_map(|&v| [v, v, v]).collect(),
        PixelFormat::L16 => px
            .chunks_exact(2)
            .flat_map(|c| [c[0], c[0], c[0]])
            .collect(),
        PixelFormat::CMYK32 => px
            .chunks_exact(4)
            .flat_map(|c| {
                let k = 255 - c[3] as u16;
                let f = |v: u8| ((255 - v as u16) * k / 255) as u8;
                [f(c[0]), f(c[1]), f(c[2])]
            })
            .collect(),
    };
    if rgb.len() != n * 3 {
        return Err(bad(
            file,
            "jpeg",
            "decoded size does not match the header".to_string(),
        ));
    }
    Ok((w, h, rgb))
}

/// [`read_png`] on bytes already in memory; `file` names them in errors.
pub fn decode_png(bytes: &[u8], file: &str) -> Result<(u32, u32, Vec<u8>), LearnError> {
    let png_err = |e: png::DecodingError| bad(file, "png", e.to_string());
    let mut dec = png::Decoder::new(Cursor::new(bytes));
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let (w, h) = {
        let info = dec.read_header_info().map_err(png_err)?;
        (info.width, info.height)
    };
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(bad(
            file,
            "png",
            format!("{w}x{h} pixels: each side must be 1..={MAX_IMAGE_SIDE}"),
        ));
    }
    let mut reader = dec.read_info().map_err(png_err)?;
    let mut buf = vec![0u8; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(png_err)?;
    let channels = match (info.color_type, info.bit_depth) {
        (png::ColorType::Grayscale, png::BitDepth::Eight) => 1,
        (png::ColorType::GrayscaleAlpha, png::BitDepth::Eight) => 2,
        (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
        (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
        (ct, bd) => {
            return Err(bad(
                file,
                "png",
                format!("unsupported output {ct:?} {bd:?}"),
            ));
        }
    };
    let (w, h) = (info.width as usize, info.height as usize);
    let mut rgb = Vec::with_capacity(w * h * 3);
    for y in 0..h {
        let start = y * info.line_size;
        let row = buf
            .get(start..start + w * channels)
            .ok_or_else(|| bad(file, "png", "decoded frame is shorter than its header"))?;
        for px in row.chunks_exact(channels) {
            if channels < 3 {
                rgb.extend_from_slice(&[px[0], px[0], px[0]]);
            } else {
                rgb.extend_from_slice(&px[..3]);
            }
        }
    }
    Ok((w as u32, h as u32, rgb))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A fresh, empty directory under the system temp dir.
    pub(crate) fn temp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("toponav-learn-data-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    }

    /// Writes a PNG of the given colour type (`channels` 1, 3 or 4) whose
    /// pixel values are a deterministic function of position.
    pub(crate) fn write_png(path: &Path, w: u32, h: u32, channels: usize) {
        let data: Vec<u8> = (0..(w * h) as usize * channels)
            .map(|i| (i * 7 % 251) as u8)
            .collect();
        let f = std::fs::File::create(path).expect("create png");
        let mut enc = png::Encoder::new(f, w, h);
        enc.set_color(match channels {
            1 => png::ColorType::Grayscale,
            3 => png::ColorType::Rgb,
            _ => png::ColorType::Rgba,
        });
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().expect("png header");
        wr.write_image_data(&data).expect("png data");
    }

    fn write_dataset(dir: &Path, bbox1: &str) {
        std::fs::create_dir_all(dir.join("images")).expect("images dir");
        write_png(&dir.join("images/000000.png"), 16, 8, 3);
        write_png(&dir.join("images/000001.png"), 16, 8, 4);
        let labels = format!(
            r#"{{"schema":1,"split":"train","width":16,"height":8,"images":[
            {{"file":"images/000000.png","world_seed":7,"scenario":"open",
              "pose":{{"x":1.0,"y":2.0,"theta":0.5}},
              "boxes":[{{"bbox":[0,0,8,8],"class":"tree","instance_id":3,"landmark":3,
                         "range":4.5,"bearing":0.1}},
                       {{"bbox":[10,2,12,8],"class":"rock","instance_id":4,"landmark":4,
                         "range":9.0,"bearing":-0.2}}]}},
            {{"file":"images/000001.png","world_seed":8,"scenario":"forest",
              "pose":{{"x":0.0,"y":0.0,"theta":0.0}},
              "boxes":[{{"bbox":{bbox1},"class":"structure","instance_id":1,"landmark":1,
                         "range":2.0,"bearing":0.0}}]}}]}}"#
        );
        std::fs::write(dir.join("labels.json"), labels).expect("labels");
    }

    #[test]
    fn sim_dataset_round_trip() {
        let dir = temp_dir("sim-ok");
        write_dataset(&dir, "[4,1,16,7]");
        let imgs = load_sim_dataset(&dir, MinBox::default()).expect("load");
        assert_eq!(imgs.len(), 2);
        assert_eq!((imgs[0].width, imgs[0].height), (16, 8));
        assert_eq!(imgs[0].rgb.len(), 16 * 8 * 3);
        // RGB pixels come back as written; RGBA drops alpha.
        assert_eq!(&imgs[0].rgb[..6], &[0, 7, 14, 21, 28, 35]);
        assert_eq!(&imgs[1].rgb[..6], &[0, 7, 14, 28, 35, 42]);
        assert_eq!(imgs[0].world_seed, Some(7));
        let b = &imgs[0].boxes;
        assert_eq!(b[0].bbox, [0.0, 0.0, 8.0, 8.0]);
        assert_eq!(b[0].class, "tree");
        assert_eq!(b[0].instance_id, Some(3));
        assert!(!b[0].ignore);
        // 2 px wide: under the 4 px minimum.
        assert!(b[1].ignore);
        assert_eq!(imgs[1].boxes[0].bbox, [4.0, 1.0, 16.0, 7.0]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_bbox_names_the_field() {
        for (name, bbox) in [
            ("x1", "[4,1,17,7]"),
            ("empty", "[4,1,4,7]"),
            ("short", "[4,1,16]"),
        ] {
            let dir = temp_dir(&format!("sim-bad-{name}"));
            write_dataset(&dir, bbox);
            match load_sim_dataset(&dir, MinBox::default()) {
                Err(LearnError::BadFile { path, field, .. }) => {
                    assert!(path.ends_with("labels.json"), "{path}");
                    assert_eq!(field, "images[1].boxes[0].bbox", "{bbox}");
                }
                other => panic!("{bbox}: expected BadFile, got {other:?}"),
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }

    #[test]
    fn wrong_schema_image_size_and_missing_file_are_errors() {
        let dir = temp_dir("sim-size");
        write_dataset(&dir, "[4,1,16,7]");
        write_png(&dir.join("images/000001.png"), 8, 8, 1);
        let e = load_sim_dataset(&dir, MinBox::default()).unwrap_err();
        assert!(e.to_string().contains("images[1].file"), "{e}");
        assert!(e.to_string().contains("8x8"), "{e}");
        std::fs::remove_file(dir.join("images/000001.png")).expect("rm");
        let e = load_sim_dataset(&dir, MinBox::default()).unwrap_err();
        assert!(matches!(e, LearnError::Io { .. }), "{e}");
        let text = std::fs::read_to_string(dir.join("labels.json")).expect("read");
        std::fs::write(
            dir.join("labels.json"),
            text.replace("\"schema\":1", "\"schema\":2"),
        )
        .expect("write");
        let e = load_sim_dataset(&dir, MinBox::default()).unwrap_err();
        assert!(e.to_string().contains("schema"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn huge_png_header_is_refused_before_decoding() {
        // A valid 5000x1 gray PNG.
        let dir = temp_dir("huge");
        write_png(&dir.join("wide.png"), 5000, 1, 1);
        let e = read_png(&dir.join("wide.png")).unwrap_err();
        assert!(e.to_string().contains("5000x1"), "{e}");
        assert!(decode_png(b"not a png", "x.png").is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn min_box_is_validated() {
        let m = MinBox {
            min_width_px: f32::NAN,
            min_height_px: 1.0,
        };
        assert!(matches!(m.validate(), Err(LearnError::Config { .. })));
        assert!(MinBox::default().is_small(&[0.0, 0.0, 3.9, 20.0]));
        assert!(!MinBox::default().is_small(&[0.0, 0.0, 4.0, 8.0]));
    }
}
