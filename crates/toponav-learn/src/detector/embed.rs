//! The landmark embedding loss: the paper's `IsNewNode` compares `f_ROI`
//! of a new detection with the nodes' features, so the features of one
//! landmark seen in different images must be near each other and those of
//! different landmarks far apart. The detection losses alone do not ask
//! for that (measured: re-identification near chance), so training adds a
//! contrastive loss (Hadsell, Chopra and LeCun, 2006) on the unit-length
//! `f_ROI` of positive windows of the same world in a batch:
//! `d^2` for the same landmark, `max(0, margin - d)^2` for different ones,
//! averaged over pairs. Not in the paper, which does not say how its
//! features are made instance-discriminative.

/// One positive window's feature in a batch.
#[derive(Debug, Clone)]
pub struct EmbedRow {
    /// Image within the batch.
    pub image: usize,
    /// Row of that image's head output.
    pub row: usize,
    /// World the image was rendered in.
    pub world: u64,
    /// Landmark instance.
    pub instance: u32,
}

/// Loss and per-row gradients on the raw (not normalised) features.
/// `feats[i]` is the `f_ROI` of `rows[i]`.
pub fn contrastive(rows: &[EmbedRow], feats: &[&[f32]], margin: f32) -> (f64, Vec<Vec<f32>>) {
    let n = rows.len();
    let dim = feats.first().map_or(0, |f| f.len());
    let mut unit = Vec::with_capacity(n);
    let mut norms = Vec::with_capacity(n);
    for f in feats {
        let norm = f.iter().map(|v| v * v).sum::<f32>().sqrt();
        norms.push(norm);
        unit.push(if norm > 1e-6 {
            f.iter().map(|v| v / norm).collect::<Vec<f32>>()
        } else {
            vec![0.0; dim]
        });
    }
    let mut du = vec![vec![0.0f32; dim]; n];
    let mut loss = 0.0f64;
    let mut pairs = 0usize;
    for i in 0..n {
        if norms[i] <= 1e-6 {
            continue;
        }
        for j in i + 1..n {
            if norms[j] <= 1e-6 || rows[i].world != rows[j].world {
                continue;
            }
            pairs += 1;
            let diff: Vec<f32> = unit[i].iter().zip(&unit[j]).map(|(a, b)| a - b).collect();
            let d = diff.iter().map(|v| v * v).sum::<f32>().sqrt();
            let coef = if rows[i].instance == rows[j].instance {
                loss += (d * d) as f64;
                2.0
            } else if d < margin {
                loss += ((margin - d) * (margin - d)) as f64;
                -2.0 * (margin - d) / d.max(1e-6)
            } else {
                0.0
            };
            if coef != 0.0 {
                for k in 0..dim {
                    du[i][k] += coef * diff[k];
                    du[j][k] -= coef * diff[k];
                }
            }
        }
    }
    if pairs == 0 {
        return (0.0, vec![vec![0.0; dim]; n]);
    }
    let scale = 1.0 / pairs as f32;
    // Through u = f / |f|: df = (du - u (u . du)) / |f|.
    let grads = (0..n)
        .map(|i| {
            if norms[i] <= 1e-6 {
                return vec![0.0; dim];
            }
            let dot: f32 = unit[i].iter().zip(&du[i]).map(|(a, b)| a * b).sum();
            (0..dim)
                .map(|k| scale * (du[i][k] - unit[i][k] * dot) / norms[i])
                .collect()
        })
        .collect();
    (loss / pairs as f64, grads)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(instance: u32) -> EmbedRow {
        EmbedRow {
            image: 0,
            row: 0,
            world: 1,
            instance,
        }
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let rows = vec![row(1), row(1), row(2)];
        let base = vec![
            vec![0.3f32, 0.5, 0.1],
            vec![0.6, 0.2, 0.4],
            vec![0.35, 0.45, 0.2],
        ];
        let loss = |f: &Vec<Vec<f32>>| {
            let refs: Vec<&[f32]> = f.iter().map(|v| v.as_slice()).collect();
            contrastive(&rows, &refs, 1.0).0
        };
        let refs: Vec<&[f32]> = base.iter().map(|v| v.as_slice()).collect();
        let (_, g) = contrastive(&rows, &refs, 1.0);
        for i in 0..3 {
            for k in 0..3 {
                let mut a = base.clone();
                a[i][k] += 1e-3;
                let mut b = base.clone();
                b[i][k] -= 1e-3;
                let num = (loss(&a) - loss(&b)) / 2e-3;
                assert!(
                    (num - g[i][k] as f64).abs() < 1e-3,
                    "{i},{k}: {num} vs {}",
                    g[i][k]
                );
            }
        }
    }
}
