//! What every learned skill's training does the same way: weights drawn from a seeded
//! generator in PyTorch's default ranges (candle's CPU generator cannot be seeded), batches
//! shuffled by it, and the weights of the best epoch kept aside and put back.

use std::collections::HashMap;

use candle_core::{Device, Tensor};
use candle_nn::VarMap;
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

/// Sets every variable of `varmap` from `rng`, in the order of their names: uniform in
/// ±1/√fan_in, PyTorch's default for its weights and its biases alike, where `fan_in` is
/// what one output of the layer reads — `hidden` for a layer whose name starts with one of
/// `recurrent` (PyTorch's rule for LSTMs and GRUs).
pub fn init_uniform(
    varmap: &VarMap,
    rng: &mut Pcg64Mcg,
    recurrent: &[&str],
    hidden: usize,
) -> Result<(), candle_core::Error> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var = &data[name];
        let shape = var.shape().clone();
        let fan_in = if recurrent.iter().any(|prefix| name.starts_with(prefix)) {
            hidden
        } else {
            let layer = name.rsplit_once('.').map_or(name.as_str(), |(layer, _)| layer);
            data.get(&format!("{layer}.weight")).map_or(1, |w| w.shape().dims().iter().skip(1).product())
        };
        let bound = 1.0 / (fan_in.max(1) as f32).sqrt();
        let values: Vec<f32> = (0..shape.elem_count()).map(|_| rng.random_range(-bound..bound)).collect();
        var.set(&Tensor::from_vec(values, shape, &Device::Cpu)?)?;
    }
    Ok(())
}

/// Sets every variable of `varmap` from `rng` as Keras initialises by default: each 2-d
/// weight (out × in) Glorot-uniform in ±√(6 / (in + out)), biases 0. Networks that follow a
/// Keras original use it; the recurrent weights get Glorot too, not Keras's orthogonal.
pub fn init_glorot(varmap: &VarMap, rng: &mut Pcg64Mcg) -> Result<(), candle_core::Error> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var = &data[name];
        let shape = var.shape().clone();
        let values: Vec<f32> = match shape.dims() {
            [out, input] if !name.rsplit('.').next().unwrap_or("").starts_with("bias") => {
                let bound = (6.0 / (*out + *input) as f32).sqrt();
                (0..shape.elem_count()).map(|_| rng.random_range(-bound..bound)).collect()
            }
            _ => vec![0.0; shape.elem_count()],
        };
        var.set(&Tensor::from_vec(values, shape, &Device::Cpu)?)?;
    }
    Ok(())
}

/// Shuffles `order` in place, Fisher–Yates from `rng`.
pub fn shuffle(order: &mut [usize], rng: &mut Pcg64Mcg) {
    for i in (1..order.len()).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
}

/// A copy of every variable's values, to put back with [`restore`].
pub fn snapshot(varmap: &VarMap) -> Result<HashMap<String, Tensor>, candle_core::Error> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    data.iter().map(|(name, var)| Ok((name.clone(), var.as_tensor().copy()?))).collect()
}

/// Puts the values of a [`snapshot`] back.
pub fn restore(varmap: &VarMap, weights: &HashMap<String, Tensor>) -> Result<(), candle_core::Error> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    for (name, var) in data.iter() {
        if let Some(tensor) = weights.get(name) {
            var.set(tensor)?;
        }
    }
    Ok(())
}
