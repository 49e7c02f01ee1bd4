//! A contact sheet of detector outputs: camera images scaled up, ground
//! truth boxes in green (ignored ones dashed grey), detections in red with
//! their `P_ROI` shown as line width.

use tiny_skia::{Color, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

/// One image with its boxes (`[x0, y0, x1, y1]` in image pixels).
pub struct Sheet<'a> {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// RGB8 pixels.
    pub rgb: &'a [u8],
    /// Ground truth: box and whether it is ignored.
    pub truth: Vec<([f32; 4], bool)>,
    /// Detections: box and score.
    pub detections: Vec<([f32; 4], f32)>,
}

/// Draws `sheets` in a grid of `cols` columns at `scale` x, 4 px apart.
pub fn contact_sheet(sheets: &[Sheet], cols: usize, scale: u32) -> Option<Pixmap> {
    let (w, h) = sheets
        .first()
        .map(|s| (s.width * scale, s.height * scale))?;
    let cols = cols.max(1);
    let rows = sheets.len().div_ceil(cols) as u32;
    let gap = 4;
    let mut pm = Pixmap::new(cols as u32 * (w + gap) + gap, rows * (h + gap) + gap)?;
    pm.fill(Color::from_rgba8(255, 255, 255, 255));
    for (i, s) in sheets.iter().enumerate() {
        let (ox, oy) = (
            gap + (i % cols) as u32 * (w + gap),
            gap + (i / cols) as u32 * (h + gap),
        );
        let stride = pm.width() as usize;
        let data = pm.data_mut();
        for y in 0..s.height * scale {
            for x in 0..s.width * scale {
                let si = (((y / scale) * s.width + x / scale) * 3) as usize;
                if si + 2 >= s.rgb.len() {
                    continue;
                }
                let di = (((oy + y) as usize) * stride + (ox + x) as usize) * 4;
                data[di..di + 4].copy_from_slice(&[s.rgb[si], s.rgb[si + 1], s.rgb[si + 2], 255]);
            }
        }
        let k = scale as f32;
        let rect = |b: &[f32; 4], rgb: [u8; 3], width: f32, dash: bool, pm: &mut Pixmap| {
            let Some(r) = Rect::from_ltrb(
                ox as f32 + b[0] * k,
                oy as f32 + b[1] * k,
                ox as f32 + b[2] * k,
                oy as f32 + b[3] * k,
            ) else {
                return;
            };
            let path = PathBuilder::from_rect(r);
            let mut paint = Paint::default();
            paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
            let stroke = Stroke {
                width,
                dash: if dash {
                    StrokeDash::new(vec![4.0, 4.0], 0.0)
                } else {
                    None
                },
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        };
        for (b, ignored) in &s.truth {
            if *ignored {
                rect(b, [150, 150, 150], 1.5, true, &mut pm);
            } else {
                rect(b, [20, 200, 40], 2.5, false, &mut pm);
            }
        }
        for (b, score) in &s.detections {
            rect(
                b,
                [230, 30, 30],
                1.0 + 2.0 * score.clamp(0.0, 1.0),
                false,
                &mut pm,
            );
        }
    }
    Some(pm)
}
