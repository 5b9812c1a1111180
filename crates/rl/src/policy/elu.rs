//! ONNX `Elu` as one tract element-wise op.
//!
//! tract-onnx expands `Elu` into five ops (exp, sub, compare, select and a broadcast constant),
//! and its broadcast comparison alone took a fifth of the policy's inference time
//! (`docs/perf.md`, "Policy inference"). [`FusedElu`] computes the same values in one pass with
//! the same vectorised exp kernel, so the fused graph's outputs equal the expanded graph's bit
//! for bit (`x` where `0 < x`, else `alpha * (exp(x) - 1)`).

use tract_onnx::model::{Onnx, ParsingContext};
use tract_onnx::pb::NodeProto;
use tract_onnx::prelude::*;
use tract_onnx::tract_core::internal::tract_linalg::Func;
use tract_onnx::tract_core::ops::Validation;
use tract_onnx::tract_core::ops::element_wise::ElementWiseMiniOp;
use tract_onnx::tract_hir::internal::{InferenceOp, expand};
use tract_onnx::tract_hir::ops::element_wise::ElementWiseOp;

/// Values per pass through the exp kernel (a stack buffer, so no allocation per call).
const BLOCK: usize = 256;

/// `elu(x) = x if 0 < x else alpha * (exp(x) - 1)`, element-wise on f32.
#[derive(Clone, Debug, PartialEq)]
pub struct FusedElu {
    /// The ONNX attribute `alpha` (default 1).
    pub alpha: f32,
}

impl Eq for FusedElu {}

impl ElementWiseMiniOp for FusedElu {
    fn name(&self) -> String {
        "FusedElu".into()
    }

    fn validation(&self) -> Validation {
        Validation::Rounding
    }

    fn eval_in_place(&self, t: &mut Tensor, _out_dt: Option<DatumType>) -> TractResult<()> {
        let mut plain = t.try_as_plain_ram_mut()?;
        elu_f32(plain.as_slice_mut::<f32>()?, self.alpha)
    }
}

/// Apply ELU to `xs` in place, [`BLOCK`] values at a time.
fn elu_f32(xs: &mut [f32], alpha: f32) -> TractResult<()> {
    let exp = Func::Exp.ew_f32()?;
    let mut buf = [0.0f32; BLOCK];
    for chunk in xs.chunks_mut(BLOCK) {
        let e = &mut buf[..chunk.len()];
        e.copy_from_slice(chunk);
        exp.run(e)?;
        for (x, &ex) in chunk.iter_mut().zip(e.iter()) {
            // `0 < x`, not `x <= 0`: NaN takes the exp branch, as in tract's expansion.
            *x = if 0.0 < *x { *x } else { alpha * (ex - 1.0) };
        }
    }
    Ok(())
}

/// The ONNX builder of `Elu` that yields [`FusedElu`].
fn elu_builder(
    _ctx: &ParsingContext,
    node: &NodeProto,
) -> TractResult<(Box<dyn InferenceOp>, Vec<String>)> {
    let alpha = node.get_attr_opt("alpha")?.unwrap_or(1.0);
    Ok((expand(ElementWiseOp(Box::new(FusedElu { alpha }))), vec![]))
}

/// Make `onnx` parse `Elu` nodes as [`FusedElu`].
pub fn register(onnx: &mut Onnx) {
    onnx.op_register.insert("Elu", elu_builder);
}
