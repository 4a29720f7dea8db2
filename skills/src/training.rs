//! What every learned skill's training does the same way: weights drawn from a seeded
//! generator in PyTorch's default ranges (candle's CPU generator cannot be seeded), batches
//! shuffled by it, the weights of the best epoch kept aside and put back, and the weights
//! written to and read from a file.

use std::collections::HashMap;

use candle_core::{Device, Shape, Tensor, Var};
use candle_nn::VarMap;
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

/// Sets every variable of `varmap`, in the order of their names (so that a seeded draw
/// gives the same weights every run), to what `values` gives for its name and shape; it
/// also sees every variable, for a rule that reads another layer's shape.
fn set_in_name_order(
    varmap: &VarMap,
    mut values: impl FnMut(&str, &Shape, &HashMap<String, Var>) -> Vec<f32>,
) -> Result<(), candle_core::Error> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var = &data[name];
        let shape = var.shape().clone();
        let numbers = values(name, &shape, &data);
        var.set(&Tensor::from_vec(numbers, shape, &Device::Cpu)?)?;
    }
    Ok(())
}

/// Sets every variable of `varmap` from `rng`: uniform in ±1/√fan_in, PyTorch's default
/// for its weights and its biases alike, where `fan_in` is what one output of the layer
/// reads — `hidden` for a layer whose name starts with one of `recurrent` (PyTorch's rule
/// for LSTMs and GRUs).
pub fn init_uniform(
    varmap: &VarMap,
    rng: &mut Pcg64Mcg,
    recurrent: &[&str],
    hidden: usize,
) -> Result<(), candle_core::Error> {
    set_in_name_order(varmap, |name, shape, data| {
        let fan_in = if recurrent.iter().any(|prefix| name.starts_with(prefix)) {
            hidden
        } else {
            let layer = name.rsplit_once('.').map_or(name, |(layer, _)| layer);
            data.get(&format!("{layer}.weight")).map_or(1, |w| w.shape().dims().iter().skip(1).product())
        };
        let bound = 1.0 / (fan_in.max(1) as f32).sqrt();
        (0..shape.elem_count()).map(|_| rng.random_range(-bound..bound)).collect()
    })
}

/// Sets every variable of `varmap` from `rng` as Keras initialises by default: each 2-d
/// weight (out × in) Glorot-uniform in ±√(6 / (in + out)), biases 0. Networks that follow a
/// Keras original use it; the recurrent weights get Glorot too, not Keras's orthogonal.
pub fn init_glorot(varmap: &VarMap, rng: &mut Pcg64Mcg) -> Result<(), candle_core::Error> {
    set_in_name_order(varmap, |name, shape, _| match shape.dims() {
        [out, input] if !name.rsplit('.').next().unwrap_or("").starts_with("bias") => {
            let bound = (6.0 / (*out + *input) as f32).sqrt();
            (0..shape.elem_count()).map(|_| rng.random_range(-bound..bound)).collect()
        }
        _ => vec![0.0; shape.elem_count()],
    })
}

/// Every variable of `varmap` by name, to save beside a model's own tensors.
pub fn weights(varmap: &VarMap) -> HashMap<String, Tensor> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    data.iter().map(|(name, var)| (name.clone(), var.as_tensor().clone())).collect()
}

/// Sets every variable of `varmap` from `tensors` read back from a file; the reason,
/// for the model's error, when one is missing or of another shape.
pub fn load_weights(varmap: &VarMap, tensors: &HashMap<String, Tensor>) -> Result<(), String> {
    let data = varmap.data().lock().unwrap_or_else(|p| p.into_inner());
    for (name, var) in data.iter() {
        let tensor = tensors.get(name).ok_or_else(|| format!("no tensor `{name}`"))?;
        if tensor.shape() != var.shape() {
            return Err(format!("`{name}` has the wrong shape"));
        }
        var.set(tensor).map_err(|e| e.to_string())?;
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
