//! COCO detection files: `images`, `annotations` and `categories`.

use std::collections::BTreeMap;
use std::path::Path;

use super::json::{arr, bad, get, num, read_json, string, uint};
use super::{read_image, relative_path, side, MinBox};
use crate::detector::sample::{GtBox, LabeledImage};
use crate::error::LearnError;

/// How far a COCO box may reach outside its image before it is an error,
/// pixels (COCO boxes are floats and a few exceed the border by rounding);
/// within this tolerance boxes are clipped to the image.
const BORDER_TOLERANCE_PX: f64 = 1.0;

/// Reads a COCO detection file (`images: [{id, file_name, width, height}]`,
/// `annotations: [{image_id, bbox: [x, y, w, h], category_id, iscrowd?}]`,
/// `categories: [{id, name}]`) and its images under `images_dir`, in the
/// order of `images`.
///
/// Boxes become `[x0, y0, x1, y1]` pixels, clipped to the image; the class
/// is the category name; `instance_id` and `world_seed` are `None`. Crowd
/// regions (`iscrowd == 1`), empty boxes and boxes smaller than `min_box`
/// get `ignore = true`. Images without annotations are kept (all negative);
/// a file without `annotations` (a test split) gives images without boxes.
///
/// PNG and JPEG images are supported (baseline and progressive JPEG, RGB,
/// grey or CMYK, converted to RGB).
pub fn load_coco(
    annotations: &Path,
    images_dir: &Path,
    min_box: MinBox,
) -> Result<Vec<LabeledImage>, LearnError> {
    min_box.validate()?;
    let file = annotations.display().to_string();
    let root = read_json(annotations)?;

    let mut categories: BTreeMap<u64, String> = BTreeMap::new();
    for (i, c) in arr(get(&root, "categories", &file, "")?, &file, "categories")?
        .iter()
        .enumerate()
    {
        let at = format!("categories[{i}]");
        let id = uint(
            get(c, "id", &file, &at)?,
            &file,
            &format!("{at}.id"),
            u64::MAX,
        )?;
        let name = string(get(c, "name", &file, &at)?, &file, &format!("{at}.name"))?;
        if categories.insert(id, name.to_string()).is_some() {
            return Err(bad(
                &file,
                format!("{at}.id"),
                format!("duplicate category id {id}"),
            ));
        }
    }

    let list = arr(get(&root, "images", &file, "")?, &file, "images")?;
    let mut index: BTreeMap<u64, usize> = BTreeMap::new();
    let mut images = Vec::with_capacity(list.len());
    for (i, e) in list.iter().enumerate() {
        let at = format!("images[{i}]");
        let id = uint(
            get(e, "id", &file, &at)?,
            &file,
            &format!("{at}.id"),
            u64::MAX,
        )?;
        let name_field = format!("{at}.file_name");
        let name = string(get(e, "file_name", &file, &at)?, &file, &name_field)?;
        let rel = relative_path(name, &file, &name_field)?;
        let supported = rel.extension().and_then(|x| x.to_str()).is_some_and(|x| {
            ["png", "jpg", "jpeg"]
                .iter()
                .any(|e| x.eq_ignore_ascii_case(e))
        });
        if !supported {
            return Err(bad(
                &file,
                name_field,
                format!("{name:?}: only PNG and JPEG images are supported; convert the images"),
            ));
        }
        let width = side(get(e, "width", &file, &at)?, &file, &format!("{at}.width"))?;
        let height = side(
            get(e, "height", &file, &at)?,
            &file,
            &format!("{at}.height"),
        )?;
        if index.insert(id, i).is_some() {
            return Err(bad(
                &file,
                format!("{at}.id"),
                format!("duplicate image id {id}"),
            ));
        }
        images.push(LabeledImage {
            source: images_dir.join(rel).display().to_string(),
            width,
            height,
            rgb: Vec::new(),
            boxes: Vec::new(),
            world_seed: None,
        });
    }

    let empty = Vec::new();
    let anns = match root.get("annotations") {
        None => &empty[..],
        Some(v) => arr(v, &file, "annotations")?,
    };
    for (i, a) in anns.iter().enumerate() {
        let at = format!("annotations[{i}]");
        let field = format!("{at}.image_id");
        let image_id = uint(get(a, "image_id", &file, &at)?, &file, &field, u64::MAX)?;
        let img = index
            .get(&image_id)
            .and_then(|&k| images.get_mut(k))
            .ok_or_else(|| bad(&file, field, format!("unknown image id {image_id}")))?;
        let field = format!("{at}.category_id");
        let cat = uint(get(a, "category_id", &file, &at)?, &file, &field, u64::MAX)?;
        let class = categories
            .get(&cat)
            .ok_or_else(|| bad(&file, field, format!("unknown category id {cat}")))?
            .clone();
        let crowd = match a.get("iscrowd") {
            None => false,
            Some(v) => uint(v, &file, &format!("{at}.iscrowd"), 1)? == 1,
        };
        let bbox = coco_box(
            get(a, "bbox", &file, &at)?,
            &file,
            &format!("{at}.bbox"),
            img,
        )?;
        let empty = bbox[2] <= bbox[0] || bbox[3] <= bbox[1];
        img.boxes.push(GtBox {
            bbox,
            class,
            instance_id: None,
            ignore: crowd || empty || min_box.is_small(&bbox),
        });
    }

    for (i, img) in images.iter_mut().enumerate() {
        let (w, h, rgb) = read_image(Path::new(&img.source))?;
        if (w, h) != (img.width, img.height) {
            return Err(bad(
                &file,
                format!("images[{i}]"),
                format!(
                    "{} is {w}x{h} pixels, the annotations say {}x{}",
                    img.source, img.width, img.height
                ),
            ));
        }
        img.rgb = rgb;
    }
    Ok(images)
}

/// A COCO `[x, y, w, h]` box as `[x0, y0, x1, y1]`, clipped to the image.
fn coco_box(
    v: &serde_json::Value,
    file: &str,
    field: &str,
    img: &LabeledImage,
) -> Result<[f32; 4], LearnError> {
    let c = arr(v, file, field)?;
    if c.len() != 4 {
        return Err(bad(
            file,
            field,
            format!("expected [x, y, w, h], found {} numbers", c.len()),
        ));
    }
    let mut xywh = [0f64; 4];
    for (k, v) in c.iter().enumerate() {
        xywh[k] = num(v, file, &format!("{field}[{k}]"))?;
    }
    let [x, y, w, h] = xywh;
    if w < 0.0 || h < 0.0 {
        return Err(bad(file, field, format!("negative size {w}x{h}")));
    }
    let (iw, ih) = (img.width as f64, img.height as f64);
    let t = BORDER_TOLERANCE_PX;
    if x < -t || y < -t || x + w > iw + t || y + h > ih + t {
        return Err(bad(
            file,
            field,
            format!("[{x}, {y}, {w}, {h}] lies outside the {iw}x{ih} image"),
        ));
    }
    let clip = |v: f64, hi: f64| v.clamp(0.0, hi) as f32;
    Ok([clip(x, iw), clip(y, ih), clip(x + w, iw), clip(y + h, ih)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detector::data::tests::{temp_dir, write_png};

    const COCO: &str = r#"{
      "images": [{"id": 10, "file_name": "a.png", "width": 20, "height": 10},
                 {"id": 11, "file_name": "sub/b.png", "width": 8, "height": 6},
                 {"id": 12, "file_name": "c.png", "width": 8, "height": 6}],
      "annotations": [
        {"id": 1, "image_id": 10, "bbox": [2.5, 1.0, 10.0, 8.0], "category_id": 3},
        {"id": 2, "image_id": 11, "bbox": [0.0, 0.0, 8.0, 6.0], "category_id": 5, "iscrowd": 1},
        {"id": 3, "image_id": 10, "bbox": [15.0, 2.0, 5.5, 8.0], "category_id": 5, "iscrowd": 0},
        {"id": 4, "image_id": 10, "bbox": [0.0, 0.0, 2.0, 2.0], "category_id": 3}],
      "categories": [{"id": 3, "name": "person"}, {"id": 5, "name": "bench"}]
    }"#;

    fn setup(name: &str, coco: &str) -> std::path::PathBuf {
        let dir = temp_dir(name);
        std::fs::create_dir_all(dir.join("img/sub")).expect("mkdir");
        write_png(&dir.join("img/a.png"), 20, 10, 3);
        write_png(&dir.join("img/sub/b.png"), 8, 6, 1);
        write_png(&dir.join("img/c.png"), 8, 6, 4);
        std::fs::write(dir.join("ann.json"), coco).expect("write");
        dir
    }

    #[test]
    fn coco_boxes_convert_to_corners() {
        let dir = setup("coco-ok", COCO);
        let imgs =
            load_coco(&dir.join("ann.json"), &dir.join("img"), MinBox::default()).expect("load");
        assert_eq!(imgs.len(), 3);
        let a = &imgs[0];
        assert_eq!((a.width, a.height, a.rgb.len()), (20, 10, 600));
        assert_eq!(a.boxes.len(), 3);
        assert_eq!(a.boxes[0].bbox, [2.5, 1.0, 12.5, 9.0]);
        assert_eq!(a.boxes[0].class, "person");
        assert!(!a.boxes[0].ignore);
        assert_eq!(a.boxes[0].instance_id, None);
        // 0.5 px past the right border: clipped.
        assert_eq!(a.boxes[1].bbox, [15.0, 2.0, 20.0, 10.0]);
        assert_eq!(a.boxes[1].class, "bench");
        // 2x2: under the minimum size.
        assert!(a.boxes[2].ignore);
        // Crowd: ignored; gray PNG expanded to RGB.
        let b = &imgs[1];
        assert!(b.boxes[0].ignore);
        assert_eq!(b.rgb.len(), 8 * 6 * 3);
        assert_eq!(&b.rgb[..6], &[0, 0, 0, 7, 7, 7]);
        // No annotations: kept, all negative.
        assert!(imgs[2].boxes.is_empty());
        assert_eq!(imgs[2].world_seed, None);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn coco_errors_name_the_field() {
        let cases = [
            (
                "\"image_id\": 11, \"bbox\"",
                "\"image_id\": 99, \"bbox\"",
                "annotations[1].image_id",
            ),
            (
                "\"category_id\": 5, \"iscrowd\": 1",
                "\"category_id\": 6",
                "annotations[1].category_id",
            ),
            (
                "[0.0, 0.0, 8.0, 6.0]",
                "[0.0, 0.0, -8.0, 6.0]",
                "annotations[1].bbox",
            ),
            (
                "\"width\": 8, \"height\": 6}]",
                "\"width\": 9, \"height\": 6}]",
                "images[2]",
            ),
            ("\"width\": 20", "\"width\": -20", "images[0].width"),
            ("c.png", "c.bmp", "images[2].file_name"),
        ];
        for (k, (from, to, field)) in cases.into_iter().enumerate() {
            assert!(COCO.contains(from), "{from}");
            let dir = setup(&format!("coco-bad-{k}"), &COCO.replacen(from, to, 1));
            match load_coco(&dir.join("ann.json"), &dir.join("img"), MinBox::default()) {
                Err(LearnError::BadFile {
                    field: f, message, ..
                }) => {
                    assert_eq!(f, field, "{to}: {message}");
                    if to.contains("bmp") {
                        assert!(message.contains("only PNG and JPEG"), "{message}");
                    }
                }
                other => panic!("{to}: expected BadFile, got {other:?}"),
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }

    #[test]
    fn jpeg_images_load_as_rgb() {
        let dir = temp_dir("coco-jpeg");
        std::fs::create_dir_all(dir.join("img")).unwrap();
        let (w, h) = (16u16, 8u16);
        let px: Vec<u8> = (0..w as usize * h as usize)
            .flat_map(|_| [200u8, 40, 40])
            .collect();
        jpeg_encoder::Encoder::new_file(dir.join("img/r.jpg"), 95)
            .unwrap()
            .encode(&px, w, h, jpeg_encoder::ColorType::Rgb)
            .unwrap();
        let ann = r#"{"images": [{"id": 1, "file_name": "r.jpg", "width": 16, "height": 8}],
            "annotations": [{"id": 1, "image_id": 1, "category_id": 3, "bbox": [2, 1, 8, 6]}],
            "categories": [{"id": 3, "name": "tree"}]}"#;
        std::fs::write(dir.join("ann.json"), ann).unwrap();
        let v = load_coco(
            &dir.join("ann.json"),
            &dir.join("img"),
            MinBox {
                min_width_px: 1.0,
                min_height_px: 1.0,
            },
        )
        .unwrap();
        assert_eq!(
            (v[0].width, v[0].height, v[0].rgb.len()),
            (16, 8, 16 * 8 * 3)
        );
        let p = &v[0].rgb[3 * 20..3 * 20 + 3];
        assert!(p[0] > 170 && p[1] < 80 && p[2] < 80, "{p:?}");
        assert_eq!(v[0].boxes[0].bbox, [2.0, 1.0, 10.0, 7.0]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
