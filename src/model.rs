//! The CNN: an ONNX model run by ONNX Runtime, checked against the model I/O contract of
//! `docs/DESIGN.md` when it loads.
//!
//! * Inputs: `frame`, float32 `[N, 3, H, W]`, N dynamic or 1, H and W fixed (the model's input
//!   size), values sRGB-encoded / 255 (see [`crate::frame::Frame::to_model_input`]); and
//!   optionally `linear`, of the same type and shape: the same values sRGB-decoded
//!   ([`colour::srgb_to_linear`]), which this module computes by table lookup, so that a model
//!   that wants the frame in linear light (for its frame statistics) need not spend a Log and an
//!   Exp over every pixel in its graph (issue #27). Nothing else.
//! * Outputs: `sh`, float32 `[N, K]`, and optionally `clip`, float32 `[N, 3]`: per channel the
//!   log of the mean true linear radiance behind the frame's clipped pixels
//!   ([`crate::frame::is_clipped`]), meaningless when the frame has none. Nothing else.
//! * Metadata `envlight.encoding` (`linear` default, or `log_scale`) and `envlight.sh_order`
//!   (1, 2 default, or 3) fix K: `linear` K = 3n, `log_scale` K = 1 + 3n, n = (order + 1)².
//!
//! The session sits behind a `Mutex` (ONNX Runtime's `Run` is thread-safe, but `ort` wants
//! `&mut Session`; the lock also keeps one estimator's intra-op thread budget honest). Every
//! `ort` call runs inside `catch_unwind`, so a panic in the binding becomes a status.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use ort::session::Session;
use ort::value::{TensorElementType, TensorRef};

use crate::colour;
use crate::error::{Error, Status};
use crate::frame::Frame;
use crate::sh::{ShCoefficients, SH_COEFFS};

/// Where the model comes from.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum ModelSource {
    /// The model embedded in the library at build time (`model/envlight.onnx`), if any.
    #[default]
    Embedded,
    /// An `.onnx` file.
    File(PathBuf),
    /// `.onnx` bytes.
    Bytes(Vec<u8>),
}

/// The model embedded in this build, if `model/envlight.onnx` existed when it was compiled.
pub fn embedded_model() -> Option<&'static [u8]> {
    #[cfg(envlight_embedded_model)]
    {
        Some(include_bytes!("../model/envlight.onnx"))
    }
    #[cfg(not(envlight_embedded_model))]
    {
        None
    }
}

/// How the model's output vector maps to SH coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputEncoding {
    /// `y = sh`, channel-major `[c*n + i]`, K = 3n.
    Linear,
    /// `sh = exp(y[0]) · y[1..]`, K = 1 + 3n (a log-intensity and a normalised shape).
    LogScale,
}

/// The most ONNX Runtime intra-op threads an estimator may ask for. A host's thread budget is its
/// own: envlight runs on one thread by default, and an unbounded request is a denial of service
/// (ONNX Runtime crashes creating 100 000 threads and stalls for a minute on 1 000). All the
/// estimators of a process together are bounded as well ([`crate::runtime::threads`]).
pub const MAX_INTRA_OP_THREADS: usize = 64;

/// The rule for `intra_op_threads` (1..=[`MAX_INTRA_OP_THREADS`]): `InvalidArgument` otherwise.
pub fn check_intra_op_threads(n: usize) -> Result<usize, Error> {
    if (1..=MAX_INTRA_OP_THREADS).contains(&n) {
        Ok(n)
    } else {
        Err(Error::invalid_argument(format!("intra_op_threads is {n}; must be 1..={MAX_INTRA_OP_THREADS}")))
    }
}

/// Options for loading a model.
#[derive(Clone, Debug)]
pub struct ModelOptions {
    /// ONNX Runtime intra-op threads (1..=[`MAX_INTRA_OP_THREADS`]; default 1).
    pub intra_op_threads: usize,
    /// Explicit `libonnxruntime.so` (absolute), first in the runtime lookup order.
    pub runtime_path: Option<PathBuf>,
    /// Let the runtime lookup end with the platform's library search ([`crate::runtime`]).
    pub runtime_search_system: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions { intra_op_threads: 1, runtime_path: None, runtime_search_system: false }
    }
}

/// A loaded, validated model.
pub struct Model {
    /// The session, and the decoded copy of the input for a model with the `linear` input
    /// (empty otherwise), reused under the one lock.
    session: Mutex<(Session, Vec<f32>)>,
    /// The session's ONNX Runtime threads, drawn from the process budget ([`crate::runtime::threads`]);
    /// returned when the model drops.
    threads: crate::runtime::threads::ThreadGrant,
    /// The preprocessed-input buffers of [`Model::estimate`] (the input, and its decoded copy
    /// for a model with the `linear` input), reused under this lock so that concurrent callers
    /// wait for them rather than each allocating `3 × H × W` floats.
    input: Mutex<(Vec<f32>, Vec<f32>)>,
    input_width: u32,
    input_height: u32,
    dynamic_batch: bool,
    encoding: OutputEncoding,
    sh_order: u32,
    output_len: usize,
    has_clip: bool,
    has_linear: bool,
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("input", &(self.input_width, self.input_height))
            .field("encoding", &self.encoding)
            .field("sh_order", &self.sh_order)
            .field("output_len", &self.output_len)
            .field("has_clip", &self.has_clip)
            .field("has_linear", &self.has_linear)
            .finish()
    }
}

/// The optional second model input (module docs).
pub const LINEAR_INPUT: &str = "linear";

/// `out[i] = srgb_to_linear(input[i])`: by the 8-bit table where the value is an 8-bit code / 255
/// (every value the library feeds), so the result is the same as the formula's, bit for bit.
fn decode_srgb(input: &[f32], out: &mut [f32]) {
    // The nearest code of `x` is the low mantissa bits of `x · 255 + 2²³` (ulp 1 there): no
    // rounding call, no branch. Out-of-range values land anywhere in 0..512 and fail the test
    // against the code's own value (a NaN past 255), so they take the formula.
    static TABLES: std::sync::OnceLock<([f32; 512], [f32; 512])> = std::sync::OnceLock::new();
    let (codes, linear) = TABLES.get_or_init(|| {
        let (u, l) = (colour::unit8_table(), colour::srgb8_to_linear_table());
        (
            std::array::from_fn(|i| u.get(i).copied().unwrap_or(f32::NAN)),
            std::array::from_fn(|i| l.get(i).copied().unwrap_or(0.0)),
        )
    });
    const MAGIC: f32 = 8_388_608.0;
    for (o, &x) in out.iter_mut().zip(input) {
        let code = ((x * 255.0 + MAGIC).to_bits() & 0x1FF) as usize;
        *o = if codes[code] == x { linear[code] } else { colour::srgb_to_linear(x) };
    }
}

fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, Error>) -> Result<T, Error> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            Err(Error::new(Status::Panic, format!("{what}: {}", Error::from_panic(p.as_ref()).message)))
        }
    }
}

impl Model {
    /// Loads a model from `source`. `Embedded` without an embedded model is `ModelInvalid`;
    /// an unreadable file is `Io`.
    pub fn load(source: &ModelSource, options: &ModelOptions) -> Result<Model, Error> {
        match source {
            ModelSource::Embedded => match embedded_model() {
                Some(b) => Self::from_bytes(b, options),
                None => Err(Error::model_invalid(
                    "this build has no embedded model (model/envlight.onnx was absent at build time); \
                     pass a model file or use the classical method",
                )),
            },
            ModelSource::File(p) => Self::from_file(p, options),
            ModelSource::Bytes(b) => Self::from_bytes(b, options),
        }
    }

    /// Loads an `.onnx` file: a regular file of at most 64 MiB (`InvalidArgument` otherwise,
    /// promptly — see [`crate::model_limits`]); unreadable is `Io`.
    pub fn from_file(path: &Path, options: &ModelOptions) -> Result<Model, Error> {
        let bytes = crate::model_limits::read_model_file(path)?;
        Self::from_bytes(&bytes, options)
            .map_err(|e| Error::new(e.status, format!("{}: {}", path.display(), e.message)))
    }

    /// Loads a model from `.onnx` bytes (initialising ONNX Runtime on first use).
    pub fn from_bytes(bytes: &[u8], options: &ModelOptions) -> Result<Model, Error> {
        check_intra_op_threads(options.intra_op_threads)?;
        if bytes.is_empty() {
            return Err(Error::model_invalid("model bytes are empty"));
        }
        crate::model_limits::check_model_size(bytes.len() as u64, "the model")?;
        crate::model_limits::check_self_contained(bytes)?;
        let rt = crate::runtime::runtime(options.runtime_path.as_deref(), options.runtime_search_system)?;
        let threads = crate::runtime::threads::grant(options.intra_op_threads);
        let session = guarded("creating the ONNX Runtime session", || {
            let builder = Session::builder(rt.environment())
                .map_err(|e| Error::model_invalid(format!("cannot create a session builder: {e}")))?;
            let threads_error = |e: ort::Error<_>| {
                Error::invalid_argument(format!("cannot set the session threads: {}", e.message()))
            };
            let builder = builder.with_intra_threads(threads.intra_op_threads()).map_err(threads_error)?;
            let mut builder = builder.with_inter_threads(1).map_err(threads_error)?;
            builder
                .commit_from_memory(bytes)
                .map_err(|e| Error::model_invalid(format!("ONNX Runtime rejected the model: {e}")))
        })?;
        Self::validate(session, threads)
    }

    fn validate(session: Session, threads: crate::runtime::threads::ThreadGrant) -> Result<Model, Error> {
        let inputs = session.inputs();
        let outputs = session.outputs();
        let input_names: Vec<&str> = inputs.iter().map(|o| o.name()).collect();
        let has_linear = input_names.contains(&LINEAR_INPUT);
        if !input_names.contains(&"frame") || inputs.len() != 1 + has_linear as usize {
            return Err(Error::model_invalid(format!(
                "the model must have an input named `frame` and at most one more, `{LINEAR_INPUT}`; it has {input_names:?}"
            )));
        }
        let frame_in = inputs.iter().find(|i| i.name() == "frame").expect("checked above");
        let names: Vec<&str> = outputs.iter().map(|o| o.name()).collect();
        let has_clip = names.contains(&"clip");
        if !names.contains(&"sh") || names.len() != 1 + has_clip as usize {
            return Err(Error::model_invalid(format!(
                "the model must have an output named `sh` and at most one more, `clip`; it has {names:?}"
            )));
        }
        if let Some(c) = outputs.iter().find(|o| o.name() == "clip") {
            let (cty, cshape) = (c.dtype().tensor_type(), c.dtype().tensor_shape());
            let cshape: Vec<i64> = cshape.map(|s| s.to_vec()).unwrap_or_default();
            if cty != Some(TensorElementType::Float32)
                || cshape.len() != 2
                || !(cshape[0] == -1 || cshape[0] == 1)
                || cshape[1] != 3
            {
                return Err(Error::model_invalid(format!(
                    "output `clip` must be float32 [N, 3]; it is {cty:?} {cshape:?}"
                )));
            }
        }
        let sh_out = outputs.iter().find(|o| o.name() == "sh").expect("checked above");
        let (ity, ishape) = (frame_in.dtype().tensor_type(), frame_in.dtype().tensor_shape());
        let ishape: Vec<i64> = ishape.map(|s| s.to_vec()).unwrap_or_default();
        if let Some(l) = inputs.iter().find(|i| i.name() == LINEAR_INPUT) {
            let (lty, lshape) = (l.dtype().tensor_type(), l.dtype().tensor_shape());
            let lshape: Vec<i64> = lshape.map(|s| s.to_vec()).unwrap_or_default();
            if lty != ity || lshape != ishape {
                return Err(Error::model_invalid(format!(
                    "input `{LINEAR_INPUT}` must have the type and shape of `frame` ({ity:?} {ishape:?}); it is {lty:?} {lshape:?}"
                )));
            }
        }
        if ity != Some(TensorElementType::Float32)
            || ishape.len() != 4
            || !(ishape[0] == -1 || ishape[0] == 1)
            || ishape[1] != 3
            || ishape[2] <= 0
            || ishape[3] <= 0
        {
            return Err(Error::model_invalid(format!(
                "input `frame` must be float32 [N, 3, H, W] with fixed H, W; it is {ity:?} {ishape:?}"
            )));
        }
        crate::model_limits::check_input_size(ishape[2], ishape[3])?;
        let (oty, oshape) = (sh_out.dtype().tensor_type(), sh_out.dtype().tensor_shape());
        let oshape: Vec<i64> = oshape.map(|s| s.to_vec()).unwrap_or_default();
        if oty != Some(TensorElementType::Float32)
            || oshape.len() != 2
            || !(oshape[0] == -1 || oshape[0] == 1)
        {
            return Err(Error::model_invalid(format!(
                "output `sh` must be float32 [N, K]; it is {oty:?} {oshape:?}"
            )));
        }
        let (encoding, sh_order) = {
            let md = session
                .metadata()
                .map_err(|e| Error::model_invalid(format!("cannot read the model metadata: {e}")))?;
            let encoding = match md.custom("envlight.encoding").as_deref().map(str::trim) {
                None | Some("linear") => OutputEncoding::Linear,
                Some("log_scale") => OutputEncoding::LogScale,
                Some(other) => {
                    return Err(Error::model_invalid(format!(
                        "metadata envlight.encoding = {other:?}; expected \"linear\" or \"log_scale\""
                    )))
                }
            };
            let order = match md.custom("envlight.sh_order").as_deref().map(str::trim) {
                None => 2,
                Some(s) => match s.parse::<u32>() {
                    Ok(o @ 1..=3) => o,
                    _ => {
                        return Err(Error::model_invalid(format!(
                            "metadata envlight.sh_order = {s:?}; expected 1, 2 or 3"
                        )))
                    }
                },
            };
            (encoding, order)
        };
        let output_len = expected_output_len(encoding, sh_order);
        if oshape[1] != output_len as i64 {
            return Err(Error::model_invalid(format!(
                "output `sh` has K = {}, but encoding {encoding:?} with SH order {sh_order} needs K = {output_len}",
                oshape[1]
            )));
        }
        let per = 3 * ishape[2] as usize * ishape[3] as usize;
        Ok(Model {
            session: Mutex::new((session, if has_linear { vec![0.0; per] } else { Vec::new() })),
            threads,
            input: Mutex::new((vec![0.0; per], if has_linear { vec![0.0; per] } else { Vec::new() })),
            input_width: ishape[3] as u32,
            input_height: ishape[2] as u32,
            dynamic_batch: ishape[0] == -1 && oshape[0] == -1,
            encoding,
            sh_order,
            output_len,
            has_clip,
            has_linear,
        })
    }

    /// The intra-op threads its session runs with: the configured count, or fewer when the
    /// process budget was short ([`crate::runtime::threads`]).
    pub fn intra_op_threads(&self) -> usize {
        self.threads.intra_op_threads()
    }

    /// The model's input size `(width, height)`.
    pub fn input_size(&self) -> (u32, u32) {
        (self.input_width, self.input_height)
    }
    pub fn encoding(&self) -> OutputEncoding {
        self.encoding
    }
    pub fn sh_order(&self) -> u32 {
        self.sh_order
    }
    /// True when the model accepts batches of any size ([`Model::run_batch`] with n > 1).
    pub fn dynamic_batch(&self) -> bool {
        self.dynamic_batch
    }
    /// True when the model has the optional `clip` output (docs/DESIGN.md).
    pub fn has_clip(&self) -> bool {
        self.has_clip
    }

    /// Like [`Model::estimate`], plus the `clip` output when the model has one: per channel
    /// the log of the mean linear radiance behind the frame's clipped pixels, in the SH
    /// contract's units. Ignore it when [`Frame::clipped_fraction`] is 0.
    pub fn estimate_with_clip(&self, frame: &Frame<'_>) -> Result<(ShCoefficients, Option<[f32; 3]>), Error> {
        let input = frame.to_model_input(self.input_width, self.input_height);
        self.run_with_clip(&input)
    }

    /// Like [`Model::run`], plus the `clip` output when the model has one (see
    /// [`Model::estimate_with_clip`]).
    pub fn run_with_clip(&self, input: &[f32]) -> Result<(ShCoefficients, Option<[f32; 3]>), Error> {
        self.run_with_clip_decoded(input, None)
    }

    /// True when the model takes the optional `linear` input (module docs).
    pub fn has_linear(&self) -> bool {
        self.has_linear
    }

    /// [`Model::run_with_clip`] with the `linear` input given (from
    /// [`Frame::write_model_inputs`]) instead of decoded here; ignored by a model without it.
    /// `InvalidArgument` when its length is not the input's.
    pub fn run_with_clip_decoded(
        &self,
        input: &[f32],
        linear: Option<&[f32]>,
    ) -> Result<(ShCoefficients, Option<[f32; 3]>), Error> {
        let (y, clip) = self.run_raw(input, 1, linear)?;
        let clip = clip.map(|c| [c[0], c[1], c[2]]);
        if clip.is_some_and(|c| c.iter().any(|v| !v.is_finite())) {
            return Err(Error::inference("the model produced a non-finite `clip` value"));
        }
        Ok((decode_output(&y, self.encoding, self.sh_order)?, clip))
    }

    /// Preprocesses `frame` and runs the model: camera-space SH27.
    pub fn estimate(&self, frame: &Frame<'_>) -> Result<ShCoefficients, Error> {
        // Held across `run`, which then takes the session lock: always in this order.
        let mut buffers = self.input.lock().unwrap_or_else(|e| e.into_inner());
        let (input, linear) = &mut *buffers;
        let decoded = self.has_linear.then_some(&mut linear[..]);
        frame.write_model_inputs(self.input_width, self.input_height, input, decoded);
        let (y, _) = self.run_raw(input, 1, self.has_linear.then_some(&linear[..]))?;
        decode_output(&y, self.encoding, self.sh_order)
    }

    /// Runs one preprocessed input (NCHW, N = 1, `3 × H × W` floats).
    pub fn run(&self, input: &[f32]) -> Result<ShCoefficients, Error> {
        Ok(self.run_batch(input, 1)?[0])
    }

    /// Runs `n` preprocessed inputs at once (`n × 3 × H × W` floats); `n > 1` needs a dynamic batch.
    pub fn run_batch(&self, input: &[f32], n: usize) -> Result<Vec<ShCoefficients>, Error> {
        let (y, _) = self.run_raw(input, n, None)?;
        y.chunks_exact(self.output_len).map(|row| decode_output(row, self.encoding, self.sh_order)).collect()
    }

    /// The raw `sh` rows (`n × K`) and, if the model has it, the `clip` rows (`n × 3`).
    fn run_raw(
        &self,
        input: &[f32],
        n: usize,
        decoded: Option<&[f32]>,
    ) -> Result<(Vec<f32>, Option<Vec<f32>>), Error> {
        let per = 3 * self.input_width as usize * self.input_height as usize;
        if n == 0 || input.len() != n * per {
            return Err(Error::invalid_argument(format!(
                "model input has {} floats; {n} x 3 x {} x {} expected",
                input.len(),
                self.input_height,
                self.input_width
            )));
        }
        if decoded.is_some_and(|d| d.len() != input.len()) {
            return Err(Error::invalid_argument("the decoded input's length is not the input's"));
        }
        if n > 1 && !self.dynamic_batch {
            return Err(Error::invalid_argument("this model has a fixed batch size of 1"));
        }
        guarded("running the model", || {
            let shape = [n as i64, 3, self.input_height as i64, self.input_width as i64];
            let tensor = TensorRef::from_array_view((shape, input))
                .map_err(|e| Error::inference(format!("cannot create the input tensor: {e}")))?;
            let mut guard = self.session.lock().unwrap_or_else(|e| e.into_inner());
            let (session, linear) = &mut *guard;
            let outputs = if !self.has_linear {
                session.run(ort::inputs!["frame" => tensor])
            } else {
                let decoded = match decoded {
                    Some(d) => d,
                    None => {
                        // A batch of more than one grows the buffer once (the one-frame paths
                        // never do).
                        linear.resize(input.len(), 0.0);
                        decode_srgb(input, linear);
                        &linear[..]
                    }
                };
                let decoded = TensorRef::from_array_view((shape, decoded))
                    .map_err(|e| Error::inference(format!("cannot create the input tensor: {e}")))?;
                session.run(ort::inputs!["frame" => tensor, LINEAR_INPUT => decoded])
            }
            .map_err(|e| Error::inference(format!("ONNX Runtime failed: {e}")))?;
            let (oshape, data) = outputs["sh"]
                .try_extract_tensor::<f32>()
                .map_err(|e| Error::inference(format!("cannot read the output `sh`: {e}")))?;
            if oshape.len() != 2 || oshape[0] != n as i64 || oshape[1] != self.output_len as i64 {
                return Err(Error::inference(format!(
                    "output `sh` has shape {:?}; [{n}, {}] expected",
                    oshape.to_vec(),
                    self.output_len
                )));
            }
            let clip = match self.has_clip {
                false => None,
                true => {
                    let (cshape, c) = outputs["clip"]
                        .try_extract_tensor::<f32>()
                        .map_err(|e| Error::inference(format!("cannot read the output `clip`: {e}")))?;
                    if cshape.len() != 2 || cshape[0] != n as i64 || cshape[1] != 3 {
                        return Err(Error::inference(format!(
                            "output `clip` has shape {:?}; [{n}, 3] expected",
                            cshape.to_vec()
                        )));
                    }
                    Some(c.to_vec())
                }
            };
            Ok((data.to_vec(), clip))
        })
    }
}

/// K for an encoding and SH order.
pub fn expected_output_len(encoding: OutputEncoding, sh_order: u32) -> usize {
    let n = ((sh_order + 1) * (sh_order + 1)) as usize;
    match encoding {
        OutputEncoding::Linear => 3 * n,
        OutputEncoding::LogScale => 1 + 3 * n,
    }
}

/// Decodes one output row into SH27 (order 1 zero-padded, order 3 truncated to bands 0-2).
/// Non-finite values (in the output or after `exp`) are an `Inference` error.
pub fn decode_output(y: &[f32], encoding: OutputEncoding, sh_order: u32) -> Result<ShCoefficients, Error> {
    if y.len() != expected_output_len(encoding, sh_order) {
        return Err(Error::inference(format!(
            "model output has {} values; {} expected",
            y.len(),
            expected_output_len(encoding, sh_order)
        )));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::inference(format!(
            "the model produced a non-finite value ({}) at output {i}",
            y[i]
        )));
    }
    let n = ((sh_order + 1) * (sh_order + 1)) as usize;
    let (scale, body) = match encoding {
        OutputEncoding::Linear => (1.0f32, y),
        OutputEncoding::LogScale => (y[0].exp(), &y[1..]),
    };
    let mut sh = ShCoefficients::zero();
    for c in 0..3 {
        for i in 0..n.min(SH_COEFFS) {
            sh.rgb[c][i] = scale * body[c * n + i];
        }
    }
    if !sh.is_finite() {
        return Err(Error::inference(format!("the decoded SH is not finite (log-scale {} overflows)", y[0])));
    }
    Ok(sh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_linear_orders() {
        let y: Vec<f32> = (0..27).map(|i| i as f32).collect();
        let sh = decode_output(&y, OutputEncoding::Linear, 2).unwrap();
        assert_eq!(sh.to_packed().to_vec(), y);
        let y4: Vec<f32> = (0..12).map(|i| 1.0 + i as f32).collect();
        let sh = decode_output(&y4, OutputEncoding::Linear, 1).unwrap();
        assert_eq!(sh.rgb[1][..4], [5.0, 6.0, 7.0, 8.0]);
        assert_eq!(sh.rgb[1][4..], [0.0; 5]);
        let y16: Vec<f32> = (0..48).map(|i| i as f32).collect();
        let sh = decode_output(&y16, OutputEncoding::Linear, 3).unwrap();
        assert_eq!(sh.rgb[2], [32.0, 33.0, 34.0, 35.0, 36.0, 37.0, 38.0, 39.0, 40.0]);
    }

    #[test]
    fn decode_log_scale_and_errors() {
        let mut y = vec![0.0f32; 28];
        y[0] = 2.0f32.ln();
        y[1] = 0.5;
        y[27] = -0.25;
        let sh = decode_output(&y, OutputEncoding::LogScale, 2).unwrap();
        assert!((sh.rgb[0][0] - 1.0).abs() < 1e-6);
        assert!((sh.rgb[2][8] + 0.5).abs() < 1e-6);
        y[0] = 100.0;
        assert_eq!(decode_output(&y, OutputEncoding::LogScale, 2).unwrap_err().status, Status::Inference);
        let mut z = vec![0.0f32; 27];
        z[3] = f32::NAN;
        assert_eq!(decode_output(&z, OutputEncoding::Linear, 2).unwrap_err().status, Status::Inference);
        assert_eq!(decode_output(&z[..26], OutputEncoding::Linear, 2).unwrap_err().status, Status::Inference);
        assert_eq!(expected_output_len(OutputEncoding::LogScale, 3), 49);
    }
}
