//! [`Models`]: what a run loads or records once and shares between its
//! tasks (trained h-DQN weights, detector models, place and distance
//! networks, teach traversals), as an explicit value instead of
//! process-wide caches.
//!
//! A command makes one `Models` and passes it to everything it runs (the
//! evaluation, the seed spread, the report), so a model is read from disk
//! once per command and the report lists the traversals that command
//! recorded. Two `Models` share nothing: a test or an embedding program
//! that wants a fresh start makes a new one. Everything cached is keyed by
//! all it was built from, and loading is deterministic, so a cached value
//! and a fresh one are identical.

use crate::error::EvalError;
use crate::paths::resolve;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use toponav_core::Experience;
use toponav_learn::detector::DetectorModel;
use toponav_learn::distance::DistanceNet;
use toponav_learn::hdqn::HdqnAgent;
use toponav_learn::place::PlaceNet;

/// A learned agent's key: method, weights folder, and its settings as JSON.
pub(crate) type LearnedKey = (String, PathBuf, String);

/// A recorded traversal: world name, seed and the traversal.
pub(crate) type Tour = (String, u64, Arc<Experience>);

/// Loaded models by resolved path.
type ModelCache<T> = Mutex<BTreeMap<PathBuf, Arc<T>>>;

/// The models and traversals of one command (see the module docs).
#[derive(Default)]
pub struct Models {
    learned: Mutex<BTreeMap<LearnedKey, Arc<HdqnAgent>>>,
    detectors: ModelCache<DetectorModel>,
    places: ModelCache<PlaceNet>,
    distances: ModelCache<DistanceNet>,
    tours: Mutex<BTreeMap<String, Tour>>,
}

impl std::fmt::Debug for Models {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Models")
            .field("learned", &lock(&self.learned).len())
            .field("detectors", &lock(&self.detectors).len())
            .field("places", &lock(&self.places).len())
            .field("distances", &lock(&self.distances).len())
            .field("tours", &lock(&self.tours).len())
            .finish()
    }
}

/// A lock that a panicking holder did not spoil: every value is inserted
/// whole, so the map is consistent.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Models {
    /// Nothing loaded yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The trained agent under `key`, or the one `load` builds (then kept).
    pub(crate) fn learned_agent(
        &self,
        key: LearnedKey,
        load: impl FnOnce() -> Result<HdqnAgent, EvalError>,
    ) -> Result<HdqnAgent, EvalError> {
        if let Some(a) = lock(&self.learned).get(&key) {
            return Ok((**a).clone());
        }
        let agent = load()?;
        lock(&self.learned).insert(key, Arc::new(agent.clone()));
        Ok(agent)
    }

    /// The detector model at `path` (see [`Models::model`]).
    pub(crate) fn detector<E>(
        &self,
        path: &str,
        load: impl FnOnce(&Path) -> Result<DetectorModel, E>,
        explain: impl FnOnce(E) -> String,
    ) -> Result<Arc<DetectorModel>, EvalError> {
        Self::model(&self.detectors, path, load, explain)
    }

    /// `placenav`'s place descriptor stored at `path`
    /// (`[experience] place_weights`), loaded once; a relative path is looked
    /// up in the working folder, then in the repository.
    pub fn place_net(&self, path: &str) -> Result<Arc<PlaceNet>, EvalError> {
        Self::model(&self.places, path, PlaceNet::load, |e| {
            format!(
                "experience.place_weights: {e} (train them with `toponav train-place`, \
                 or set [experience] place_descriptor = \"features\")"
            )
        })
    }

    /// `ving`/`ltvn`'s temporal-distance network stored at `path`
    /// (`[experience] distance_weights`), loaded once; a relative path is
    /// looked up in the working folder, then in the repository.
    pub fn distance_net(&self, path: &str) -> Result<Arc<DistanceNet>, EvalError> {
        Self::model(&self.distances, path, DistanceNet::load, |e| {
            format!(
                "experience.distance_weights: {e} (train them with `toponav train-distance`, \
                 or set [experience] distance_model = \"ridge\")"
            )
        })
    }

    /// The model stored at `path` (a relative path is looked up in the
    /// working folder, then in the repository), loaded with `load` once and
    /// kept in `cache`; a load error becomes an input error whose message
    /// is `explain(error)`.
    fn model<T, E>(
        cache: &ModelCache<T>,
        path: &str,
        load: impl FnOnce(&Path) -> Result<T, E>,
        explain: impl FnOnce(E) -> String,
    ) -> Result<Arc<T>, EvalError> {
        let p = resolve(path);
        let mut cache = lock(cache);
        if let Some(m) = cache.get(&p) {
            return Ok(m.clone());
        }
        let model = Arc::new(load(&p).map_err(|e| EvalError::Input {
            path: p.clone(),
            message: explain(e),
        })?);
        cache.insert(p, model.clone());
        Ok(model)
    }

    /// The traversal recorded under `key`, if any.
    pub(crate) fn tour(&self, key: &str) -> Option<Arc<Experience>> {
        lock(&self.tours).get(key).map(|t| t.2.clone())
    }

    /// Keeps a recorded traversal (recorded outside the lock, as worlds
    /// are taught in parallel; a traversal is deterministic, so a
    /// duplicate is identical).
    pub(crate) fn keep_tour(&self, key: String, tour: Tour) {
        lock(&self.tours).insert(key, tour);
    }

    /// The traversals recorded so far, in key order.
    pub(crate) fn tours(&self) -> Vec<Tour> {
        lock(&self.tours).values().cloned().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_is_loaded_once_per_value_and_errors_name_the_file() {
        let models = Models::new();
        let mut loads = 0;
        let mut load = |_: &Path| -> Result<DistanceNet, String> {
            loads += 1;
            Err("broken".into())
        };
        let e = Models::model(
            &models.distances,
            "no/such/net.safetensors",
            &mut load,
            |e| format!("net: {e}"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("no/such/net.safetensors"), "{e}");
        assert!(e.to_string().contains("net: broken"), "{e}");
        // A failed load is not kept: the next call tries again.
        let _ = Models::model(
            &models.distances,
            "no/such/net.safetensors",
            &mut load,
            |e| e,
        );
        assert_eq!(loads, 2);
        // A loaded model is kept: the second call does not load again.
        let cache: ModelCache<u32> = ModelCache::default();
        let mut ok_loads = 0;
        let mut ok = |_: &Path| -> Result<u32, String> {
            ok_loads += 1;
            Ok(7)
        };
        let a = Models::model(&cache, "some/model", &mut ok, |e| e).unwrap();
        let b = Models::model(&cache, "some/model", &mut ok, |e| e).unwrap();
        assert!(Arc::ptr_eq(&a, &b) && *a == 7);
        assert_eq!(ok_loads, 1);
        // Two values share nothing.
        assert!(Models::new().tours().is_empty());
        models.keep_tour("k".into(), ("w".into(), 7, Arc::new(Experience::default())));
        assert_eq!(models.tours().len(), 1);
        assert!(models.tour("k").is_some() && models.tour("x").is_none());
        assert!(Models::new().tour("k").is_none());
    }
}
