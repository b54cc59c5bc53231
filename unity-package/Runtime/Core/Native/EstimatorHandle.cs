// SafeHandle around envlight_estimator*: freed exactly once (by the SafeHandle machinery), never
// while a P/Invoke call is using it (the marshaller AddRefs the handle for each call). In the Unity
// layer every handle is created, used and freed on the estimation worker thread (EstimatorPool).
using System;
using System.Runtime.InteropServices;
using System.Text;
using Microsoft.Win32.SafeHandles;

namespace EnvLight
{
    /// <summary>Managed view of envlight_config, with strings instead of pointers. Treat an instance as immutable
    /// once handed to the worker: to change a setting, make a new one (the worker then recreates the estimator).</summary>
    public sealed class EstimatorOptions
    {
        /// <summary>null = library default (CNN when a model is embedded, else classical).</summary>
        public EnvLightMethod? Method;
        /// <summary>.onnx model file, or null for the model embedded in the library.</summary>
        public string ModelPath;
        /// <summary>Absolute path of the ONNX Runtime library, tried first; null = default lookup (ENVLIGHT_ORT_PATH, then
        /// next to libenvlight). A relative path is rejected by the library (InvalidArgument): nothing is searched
        /// relative to the working directory.</summary>
        public string RuntimePath;
        /// <summary>true = end the ONNX Runtime lookup with the platform's own library search (envlight_config.runtime_search_system).
        /// Off by default: the library then loads ONNX Runtime only from the absolute places it documents.</summary>
        public bool RuntimeSearchSystem;
        /// <summary>ONNX Runtime intra-op threads, 1..<see cref="MaxIntraOpThreads"/>; checked here before the native call.</summary>
        public uint IntraOpThreads = 1;

        /// <summary>The library's bound on intra_op_threads (src/model.rs MAX_INTRA_OP_THREADS; the header documents
        /// 1..=64). NativeTests checks that it equals the header's and the library's.</summary>
        public const uint MaxIntraOpThreads = 64;
        /// <summary>Horizontal field of view of the camera (degrees), used by the classical estimator.</summary>
        public float HorizontalFovDegrees = 75f;
        /// <summary>
        /// Half-life (s) of the native temporal smoothing. With the capture orientation passed to
        /// envlight_estimate the library smooths in WORLD space (src/estimator.rs), so the Unity layer
        /// uses it instead of a C# copy; 0 = off.
        /// </summary>
        public float SmoothingHalfLifeSeconds = 0f;
        public bool Dering = true;
        public bool FallbackToClassical = true;
        /// <summary>
        /// envlight_config.world_probe: frames passed WITH an orientation are fused into the native
        /// world-space light probe (coverage grows as the camera looks around). Turn it off for a stream
        /// whose frames are not views of the room from the camera (e.g. per-object crops). Default on.
        /// </summary>
        public bool WorldProbe = true;
        /// <summary>
        /// envlight_config.hysteresis_enter / _exit: the native hysteresis of the (smoothed, world-space)
        /// estimate. A settled estimate holds still until it would change by more than Enter (relative
        /// L2 of the 27 SH), then follows until its change per frame is under Exit. Finite,
        /// 0 &lt;= Exit &lt;= Enter (else envlight_estimator_new fails with InvalidArgument); 0 = off.
        /// Applies to frames with a timestamp. Defaults 0 (the library's); EnvLightManager uses 0.04 / 0.01.
        /// </summary>
        public float HysteresisEnter, HysteresisExit;

        public bool SameConfig(EstimatorOptions o)
        {
            if (ReferenceEquals(this, o)) return true;
            if (o == null) return false;
            return Method == o.Method && ModelPath == o.ModelPath && RuntimePath == o.RuntimePath
                && RuntimeSearchSystem == o.RuntimeSearchSystem && IntraOpThreads == o.IntraOpThreads
                && HorizontalFovDegrees.Equals(o.HorizontalFovDegrees) && SmoothingHalfLifeSeconds.Equals(o.SmoothingHalfLifeSeconds)
                && Dering == o.Dering && FallbackToClassical == o.FallbackToClassical
                && WorldProbe == o.WorldProbe && HysteresisEnter.Equals(o.HysteresisEnter) && HysteresisExit.Equals(o.HysteresisExit);
        }

        public EstimatorOptions Clone() { return (EstimatorOptions)MemberwiseClone(); }
    }

    public sealed class EstimatorHandle : SafeHandleZeroOrMinusOneIsInvalid
    {
        // Needed by the marshaller for `out EstimatorHandle`.
        public EstimatorHandle() : base(true) { }

        /// <summary>The status envlight_estimator_new returned (Ok, or OkFallback when the classical estimator replaced the CNN).</summary>
        public EnvLightStatus CreationStatus { get; internal set; }

        /// <summary>Whether this estimator was created with the world probe on (EstimatorOptions.WorldProbe).</summary>
        public bool WorldProbe { get; internal set; }

        protected override bool ReleaseHandle()
        {
            return Native.envlight_estimator_free(handle) == 0;
        }

        /// <summary>
        /// Creates an estimator (the slow call: initialises ONNX Runtime and the model).
        /// Throws EnvLightException on error, DllNotFoundException when the native library is missing.
        /// </summary>
        public static EstimatorHandle Create(EstimatorOptions options)
        {
            if (options == null) options = new EstimatorOptions();
            // Rejected here as the library would (ENVLIGHT_ERR_INVALID_ARGUMENT), before anything native runs:
            // an unbounded thread count is a denial of service inside ONNX Runtime.
            if (options.IntraOpThreads < 1 || options.IntraOpThreads > EstimatorOptions.MaxIntraOpThreads)
                throw new EnvLightException(EnvLightStatus.InvalidArgument, "ENVLIGHT_ERR_INVALID_ARGUMENT", "EstimatorHandle.Create",
                    "IntraOpThreads is " + options.IntraOpThreads + "; must be 1.." + EstimatorOptions.MaxIntraOpThreads);
            var cfg = envlight_config.Sized();
            Native.Check(Native.envlight_config_default(ref cfg), "envlight_config_default");
            if (options.Method.HasValue) cfg.method = (uint)options.Method.Value;
            cfg.intra_op_threads = options.IntraOpThreads;
            cfg.hfov_deg = options.HorizontalFovDegrees;
            cfg.smoothing_half_life_s = options.SmoothingHalfLifeSeconds;
            cfg.dering = options.Dering ? 1u : 0u;
            cfg.fallback_to_classical = options.FallbackToClassical ? 1u : 0u;
            cfg.world_probe = options.WorldProbe ? 1u : 0u;
            cfg.hysteresis_enter = options.HysteresisEnter;
            cfg.hysteresis_exit = options.HysteresisExit;
            cfg.runtime_search_system = options.RuntimeSearchSystem ? 1u : 0u;
            IntPtr model = Utf8Alloc(options.ModelPath), runtime = Utf8Alloc(options.RuntimePath);
            try
            {
                cfg.model_path = model;
                cfg.runtime_path = runtime;
                EstimatorHandle h;
                int status = Native.envlight_estimator_new(ref cfg, out h);
                if (status < 0)
                {
                    if (h != null) h.SetHandleAsInvalid();
                    Native.Check(status, "envlight_estimator_new");
                }
                h.CreationStatus = (EnvLightStatus)status;
                h.WorldProbe = options.WorldProbe;
                return h;
            }
            finally
            {
                if (model != IntPtr.Zero) Marshal.FreeHGlobal(model);
                if (runtime != IntPtr.Zero) Marshal.FreeHGlobal(runtime);
            }
        }

        static IntPtr Utf8Alloc(string s)
        {
            if (s == null) return IntPtr.Zero;
            var bytes = Encoding.UTF8.GetBytes(s);
            IntPtr p = Marshal.AllocHGlobal(bytes.Length + 1);
            Marshal.Copy(bytes, 0, p, bytes.Length);
            Marshal.WriteByte(p, bytes.Length, 0);
            return p;
        }

        /// <summary>True when the estimator runs the classical fallback instead of the configured CNN.</summary>
        public bool UsesFallback
        {
            get
            {
                uint v;
                Native.Check(Native.envlight_estimator_uses_fallback(this, out v), "envlight_estimator_uses_fallback");
                return v != 0;
            }
        }

        public void ResetTemporalState()
        {
            Native.Check(Native.envlight_estimator_reset(this), "envlight_estimator_reset");
        }

        /// <summary>
        /// envlight_estimator_radiance: the world probe's radiance from <paramref name="count"/> world directions
        /// (x y z each, any length) into <paramref name="outRgb"/> (3 floats each), frame units. False (nothing written)
        /// while the probe has no frame (ENVLIGHT_ERR_NO_PROBE); other errors throw.
        /// </summary>
        public bool TryRadiance(float[] directionsXyz, int count, float[] outRgb)
        {
            if (directionsXyz == null) throw new ArgumentNullException("directionsXyz");
            if (outRgb == null) throw new ArgumentNullException("outRgb");
            if (count < 0 || directionsXyz.Length < 3L * count || outRgb.Length < 3L * count)
                throw new ArgumentException("the arrays must hold 3 floats per direction", "count");
            int status = Native.envlight_estimator_radiance(this, directionsXyz, (UIntPtr)(uint)count, outRgb);
            if (status == (int)EnvLightStatus.NoProbe) return false;
            Native.Check(status, "envlight_estimator_radiance");
            return true;
        }

        /// <summary>
        /// envlight_estimator_cubemap into <paramref name="buffer"/> (at least <see cref="Native.CubemapSize"/> bytes):
        /// the world probe's radiance as a prefiltered cube map in Unity's face order and orientation. False (nothing
        /// written) while the probe has no frame; other errors throw.
        /// </summary>
        public bool TryCubemap(int faceSize, int mipCount, EnvLightCubemapFormat format, byte[] buffer)
        {
            if (buffer == null) throw new ArgumentNullException("buffer");
            if (faceSize < 0 || mipCount < 0) throw new ArgumentOutOfRangeException(faceSize < 0 ? "faceSize" : "mipCount");
            int status = Native.envlight_estimator_cubemap(this, (uint)faceSize, (uint)mipCount, (uint)format, buffer, (UIntPtr)(uint)buffer.Length);
            if (status == (int)EnvLightStatus.NoProbe) return false;
            Native.Check(status, "envlight_estimator_cubemap");
            return true;
        }
    }

    /// <summary>Managed copy of envlight_result (reusable: <see cref="NativeEstimator.EstimateInto"/> overwrites it).</summary>
    public sealed class NativeEstimate
    {
        public EnvLightStatus Status;
        public readonly float[] ShCamera = new float[27];
        public readonly float[] ShWorld = new float[27];
        /// <summary>Unit vector toward the dominant light, world space (camera space without an orientation).</summary>
        public readonly float[] LightDirection = new float[3];
        public readonly float[] LightColor = new float[3];
        public readonly float[] AmbientWorld = new float[27];
        public bool UsedFallback;
        /// <summary>envlight_result.coverage: fraction of the sphere the native world probe has seen, 0..1
        /// (0 when the frame was estimated alone: no orientation, or WorldProbe off).</summary>
        public float Coverage;
        /// <summary>envlight_result.frames_fused: frames fused into the world probe since it last (re)started
        /// (reset, or a scene change it detected); 0 when the frame was estimated alone.</summary>
        public uint FramesFused;
    }

    public static class NativeEstimator
    {
        /// <summary>
        /// envlight_estimate on tightly packed RGBA8 pixels. <paramref name="orientationXyzw"/> is the
        /// camera-to-world rotation of the image (Unity axes) or null (world = camera);
        /// <paramref name="timestampSeconds"/> drives the native smoothing (NaN = no smoothing step).
        /// </summary>
        public static NativeEstimate Estimate(EstimatorHandle estimator, byte[] rgba, int width, int height,
            EnvLightOrigin origin, EnvLightEncoding encoding, float[] orientationXyzw, double timestampSeconds)
        {
            var r = new NativeEstimate();
            EstimateInto(estimator, rgba, width, height, origin, encoding, orientationXyzw, timestampSeconds, r);
            return r;
        }

        /// <summary>As <see cref="Estimate"/>, writing into <paramref name="into"/>: no managed allocation on success.</summary>
        public static void EstimateInto(EstimatorHandle estimator, byte[] rgba, int width, int height,
            EnvLightOrigin origin, EnvLightEncoding encoding, float[] orientationXyzw, double timestampSeconds, NativeEstimate into)
        {
            EstimateInto(estimator, rgba, width, height, origin, encoding, orientationXyzw, timestampSeconds, 0f, into);
        }

        /// <summary>
        /// As above, with the frame's relative exposure (envlight_frame.exposure: linear pixel value =
        /// radiance x exposure, any unit constant from frame to frame; 0 = unknown, the world probe then
        /// estimates exposure ratios from the overlap with what it has seen; negative = InvalidArgument).
        /// </summary>
        public static unsafe void EstimateInto(EstimatorHandle estimator, byte[] rgba, int width, int height,
            EnvLightOrigin origin, EnvLightEncoding encoding, float[] orientationXyzw, double timestampSeconds, float exposure, NativeEstimate into)
        {
            if (estimator == null) throw new ArgumentNullException("estimator");
            if (rgba == null) throw new ArgumentNullException("rgba");
            if (into == null) throw new ArgumentNullException("into");
            if (orientationXyzw != null && orientationXyzw.Length < 4) throw new ArgumentException("orientation needs 4 floats", "orientationXyzw");
            var res = envlight_result.Sized();
            int status;
            fixed (byte* px = rgba)
            {
                var frame = new envlight_frame
                {
                    struct_size = EnvLightAbi.SizeOf<envlight_frame>(),
                    data = (IntPtr)px,
                    data_len = (UIntPtr)(ulong)rgba.Length,
                    width = (uint)Math.Max(0, width),
                    height = (uint)Math.Max(0, height),
                    stride_bytes = (UIntPtr)(ulong)((long)Math.Max(0, width) * 4),
                    format = (uint)EnvLightPixelFormat.Rgba8,
                    origin = (uint)origin,
                    encoding = (uint)encoding,
                    exposure = exposure,
                };
                if (orientationXyzw != null)
                {
                    fixed (float* q = orientationXyzw)
                        status = Native.envlight_estimate(estimator, ref frame, q, timestampSeconds, ref res);
                }
                else
                {
                    status = Native.envlight_estimate(estimator, ref frame, null, timestampSeconds, ref res);
                }
            }
            into.Status = Native.Check(status, "envlight_estimate");
            for (int i = 0; i < 27; i++)
            {
                into.ShCamera[i] = res.sh_camera[i];
                into.ShWorld[i] = res.sh_world[i];
                into.AmbientWorld[i] = res.ambient_world[i];
            }
            for (int i = 0; i < 3; i++)
            {
                into.LightDirection[i] = res.light_direction[i];
                into.LightColor[i] = res.light_color[i];
            }
            into.UsedFallback = res.used_fallback != 0;
            into.Coverage = res.coverage;
            into.FramesFused = res.frames_fused;
        }

        /// <summary>
        /// The worker's per-frame call: envlight_estimate WITH the capture orientation, timestamp and
        /// exposure, so the library fuses the frame into its world probe (when the stream's options have
        /// WorldProbe on), rotates to world space, smooths, applies its hysteresis and extracts the
        /// dominant light; then
        /// the world-space SH are converted to Unity's SphericalHarmonicsL2 form (envlight_sh_to_unity).
        /// <paramref name="scratch"/> and <paramref name="orientation"/> (4 floats) are caller-owned
        /// buffers so the steady state allocates nothing.
        /// </summary>
        public static void Process(EstimatorHandle estimator, FrameJob job, EstimationOutput output, NativeEstimate scratch, float[] orientation)
        {
            if (job == null) throw new ArgumentNullException("job");
            if (output == null) throw new ArgumentNullException("output");
            orientation[0] = job.Qx; orientation[1] = job.Qy; orientation[2] = job.Qz; orientation[3] = job.Qw;
            EstimateInto(estimator, job.Pixels, job.Width, job.Height,
                job.Origin == FrameOrigin.BottomLeft ? EnvLightOrigin.BottomLeft : EnvLightOrigin.TopLeft,
                job.Encoding, orientation, job.Timestamp, job.Exposure, scratch);
            output.Status = (int)scratch.Status;
            output.UsedFallback = scratch.UsedFallback || scratch.Status == EnvLightStatus.OkFallback;
            Native.Check(Native.envlight_sh_to_unity(scratch.ShWorld, output.UnityShWorld), "envlight_sh_to_unity");
            Native.Check(Native.envlight_sh_to_unity(scratch.AmbientWorld, output.UnityAmbientWorld), "envlight_sh_to_unity");
            Array.Copy(scratch.LightDirection, output.LightDirectionWorld, 3);
            Array.Copy(scratch.LightColor, output.LightColor, 3);
            // null = "not estimated" (the stream does not fuse a world probe), as in EnvLightEstimate.
            output.Coverage = estimator.WorldProbe ? scratch.Coverage : (float?)null;
            output.FramesFused = estimator.WorldProbe ? scratch.FramesFused : (long?)null;
            WriteCubemap(estimator, job, output);
        }

        /// <summary>
        /// The reflection cube map a job asks for (<see cref="FrameJob.CubemapFaceSize"/> &gt; 0), in half floats, into the
        /// output's buffer, which is (re)allocated only when the size changes (outputs are pooled). The probe has no frame
        /// yet, or the stream has no world probe: no cube map (HasCubemap false), not an error.
        /// </summary>
        static void WriteCubemap(EstimatorHandle estimator, FrameJob job, EstimationOutput output)
        {
            output.HasCubemap = false;
            if (job.CubemapFaceSize <= 0 || !estimator.WorldProbe) return;
            int mips = job.CubemapMipCount > 0 ? job.CubemapMipCount : Native.FullMipChain(job.CubemapFaceSize);
            int bytes = Native.CubemapSize(job.CubemapFaceSize, mips, EnvLightCubemapFormat.Rgba16F);
            if (output.Cubemap == null || output.Cubemap.Length != bytes) output.Cubemap = new byte[bytes];
            if (!estimator.TryCubemap(job.CubemapFaceSize, mips, EnvLightCubemapFormat.Rgba16F, output.Cubemap)) return;
            output.HasCubemap = true;
            output.CubemapFaceSize = job.CubemapFaceSize;
            output.CubemapMipCount = mips;
        }

        /// <summary>Allocating convenience around <see cref="Process(EstimatorHandle, FrameJob, EstimationOutput, NativeEstimate, float[])"/> (tests).</summary>
        public static EstimationOutput Process(EstimatorHandle estimator, FrameJob job)
        {
            var o = new EstimationOutput();
            Process(estimator, job, o, new NativeEstimate(), new float[4]);
            return o;
        }
    }
}
