//! A flat parameter store: every trainable tensor of a model lives in one
//! `Vec<f32>`, named and shaped, so optimisers, gradient sums across
//! threads and weight files treat the model as one vector.

use rand::Rng;
use rand_distr::{Distribution, Normal};

/// Where one tensor lives in the store.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamRef {
    /// First element in the flat vector.
    pub offset: usize,
    /// Number of elements.
    pub len: usize,
}

impl ParamRef {
    /// The tensor in a flat vector (parameters or gradients).
    pub fn of<'a>(&self, flat: &'a [f32]) -> &'a [f32] {
        &flat[self.offset..self.offset + self.len]
    }
    /// The tensor in a flat vector, mutable.
    pub fn of_mut<'a>(&self, flat: &'a mut [f32]) -> &'a mut [f32] {
        &mut flat[self.offset..self.offset + self.len]
    }
}

/// One named tensor.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamEntry {
    /// Dotted name, e.g. `backbone.stage2.block0.conv1.weight`.
    pub name: String,
    /// Shape (row-major).
    pub shape: Vec<usize>,
    /// Location.
    pub at: ParamRef,
}

/// How a new tensor is initialised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Init {
    /// All zeros.
    Zeros,
    /// A constant.
    Const(f32),
    /// He (Kaiming) normal for ReLU layers: sd `sqrt(2 / fan_in)`.
    He {
        /// Inputs per output unit.
        fan_in: usize,
    },
    /// Uniform `+- sqrt(1 / fan_in)` (PyTorch's default for linear layers).
    Uniform {
        /// Inputs per output unit.
        fan_in: usize,
    },
}

/// The store.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParamStore {
    /// All parameters.
    pub data: Vec<f32>,
    /// Their names and shapes, in creation order.
    pub entries: Vec<ParamEntry>,
}

impl ParamStore {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a tensor and initialises it from `rng`.
    pub fn add<R: Rng + ?Sized>(
        &mut self,
        name: impl Into<String>,
        shape: &[usize],
        init: Init,
        rng: &mut R,
    ) -> ParamRef {
        let len: usize = shape.iter().product();
        let at = ParamRef {
            offset: self.data.len(),
            len,
        };
        match init {
            Init::Zeros => self.data.extend(std::iter::repeat_n(0.0, len)),
            Init::Const(c) => self.data.extend(std::iter::repeat_n(c, len)),
            Init::He { fan_in } => {
                let sd = (2.0 / fan_in.max(1) as f32).sqrt();
                let n = Normal::new(0.0f32, sd).unwrap_or_else(|_| Normal::new(0.0, 1.0).unwrap());
                self.data.extend((0..len).map(|_| n.sample(rng)));
            }
            Init::Uniform { fan_in } => {
                let a = (1.0 / fan_in.max(1) as f32).sqrt();
                self.data.extend((0..len).map(|_| rng.random_range(-a..=a)));
            }
        }
        self.entries.push(ParamEntry {
            name: name.into(),
            shape: shape.to_vec(),
            at,
        });
        at
    }

    /// Number of scalars.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// Whether the store is empty.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// A zeroed gradient vector of the right length.
    pub fn zeros(&self) -> Vec<f32> {
        vec![0.0; self.data.len()]
    }

    /// The entry called `name`.
    pub fn entry(&self, name: &str) -> Option<&ParamEntry> {
        self.entries.iter().find(|e| e.name == name)
    }
}
