// SafeHandle around envlight_estimator*: freed exactly once (by the SafeHandle machinery), never
// while a P/Invoke call is using it (the marshaller AddRefs the handle for each call).
using System;
using System.Runtime.InteropServices;
using System.Text;
using Microsoft.Win32.SafeHandles;

namespace EnvLight
{
    /// <summary>Managed view of envlight_config, with strings instead of pointers.</summary>
    public sealed class EstimatorOptions
    {
        /// <summary>null = library default (CNN when a model is embedded, else classical).</summary>
        public EnvLightMethod? Method;
        /// <summary>.onnx model file, or null for the model embedded in the library.</summary>
        public string ModelPath;
        /// <summary>Explicit path of the ONNX Runtime library, tried first; null = default lookup (next to libenvlight first).</summary>
        public string RuntimePath;
        public uint IntraOpThreads = 1;
        /// <summary>Horizontal field of view of the camera (degrees), used by the classical estimator.</summary>
        public float HorizontalFovDegrees = 75f;
        /// <summary>Native camera-space smoothing; the Unity layer keeps it 0 and smooths in world space instead.</summary>
        public float NativeSmoothingHalfLifeSeconds = 0f;
        public bool Dering = true;
        public bool FallbackToClassical = true;
    }

    public sealed class EstimatorHandle : SafeHandleZeroOrMinusOneIsInvalid
    {
        // Needed by the marshaller for `out EstimatorHandle`.
        public EstimatorHandle() : base(true) { }

        /// <summary>The status envlight_estimator_new returned (Ok, or OkFallback when the classical estimator replaced the CNN).</summary>
        public EnvLightStatus CreationStatus { get; internal set; }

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
            envlight_config cfg;
            Native.Check(Native.envlight_config_default(out cfg), "envlight_config_default");
            if (options.Method.HasValue) cfg.method = (uint)options.Method.Value;
            cfg.intra_op_threads = options.IntraOpThreads;
            cfg.hfov_deg = options.HorizontalFovDegrees;
            cfg.smoothing_half_life_s = options.NativeSmoothingHalfLifeSeconds;
            cfg.dering = options.Dering ? 1u : 0u;
            cfg.fallback_to_classical = options.FallbackToClassical ? 1u : 0u;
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
    }

    /// <summary>Managed copy of envlight_result.</summary>
    public sealed class NativeEstimate
    {
        public EnvLightStatus Status;
        public readonly float[] ShCamera = new float[27];
        public readonly float[] ShWorld = new float[27];
        public readonly float[] LightDirection = new float[3];
        public readonly float[] LightColor = new float[3];
        public readonly float[] AmbientWorld = new float[27];
        public bool UsedFallback;
    }

    public static class NativeEstimator
    {
        /// <summary>
        /// envlight_estimate on tightly packed RGBA8 pixels. <paramref name="orientationXyzw"/> may be
        /// null (world = camera). Use NaN as timestamp for no native smoothing step.
        /// </summary>
        public static unsafe NativeEstimate Estimate(EstimatorHandle estimator, byte[] rgba, int width, int height,
            EnvLightOrigin origin, EnvLightEncoding encoding, float[] orientationXyzw, double timestampSeconds)
        {
            if (estimator == null) throw new ArgumentNullException("estimator");
            if (rgba == null) throw new ArgumentNullException("rgba");
            if (orientationXyzw != null && orientationXyzw.Length < 4) throw new ArgumentException("orientation needs 4 floats", "orientationXyzw");
            var r = new NativeEstimate();
            envlight_result res;
            int status;
            fixed (byte* px = rgba)
            {
                var frame = new envlight_frame
                {
                    data = (IntPtr)px,
                    data_len = (UIntPtr)(ulong)rgba.Length,
                    width = (uint)Math.Max(0, width),
                    height = (uint)Math.Max(0, height),
                    stride_bytes = (UIntPtr)(ulong)((long)Math.Max(0, width) * 4),
                    format = (uint)EnvLightPixelFormat.Rgba8,
                    origin = (uint)origin,
                    encoding = (uint)encoding,
                };
                if (orientationXyzw != null)
                {
                    fixed (float* q = orientationXyzw)
                        status = Native.envlight_estimate(estimator, ref frame, q, timestampSeconds, out res);
                }
                else
                {
                    status = Native.envlight_estimate(estimator, ref frame, null, timestampSeconds, out res);
                }
            }
            r.Status = Native.Check(status, "envlight_estimate");
            for (int i = 0; i < 27; i++)
            {
                r.ShCamera[i] = res.sh_camera[i];
                r.ShWorld[i] = res.sh_world[i];
                r.AmbientWorld[i] = res.ambient_world[i];
            }
            for (int i = 0; i < 3; i++)
            {
                r.LightDirection[i] = res.light_direction[i];
                r.LightColor[i] = res.light_color[i];
            }
            r.UsedFallback = res.used_fallback != 0;
            return r;
        }

        /// <summary>
        /// The worker's processor: estimate in camera space, rotate to world with the capture pose
        /// (envlight_sh_rotate), then convert to Unity form (envlight_sh_to_unity). Rotation must
        /// come first: Unity's per-coefficient scale is not constant within band 2.
        /// </summary>
        public static EstimationOutput Process(EstimatorHandle estimator, FrameJob job)
        {
            var est = Estimate(estimator, job.Pixels, job.Width, job.Height,
                job.Origin == FrameOrigin.BottomLeft ? EnvLightOrigin.BottomLeft : EnvLightOrigin.TopLeft,
                EnvLightEncoding.Srgb, null, double.NaN);
            var q = new[] { job.Qx, job.Qy, job.Qz, job.Qw };
            var shWorld = Native.ShRotate(est.ShCamera, q);
            var ambWorld = Native.ShRotate(est.AmbientWorld, q);  // camera space here: no orientation was passed
            var output = new EstimationOutput
            {
                Status = (int)est.Status,
                UsedFallback = est.UsedFallback || est.Status == EnvLightStatus.OkFallback,
            };
            Array.Copy(Native.ShToUnity(shWorld), output.UnityShWorld, 27);
            Array.Copy(Native.ShToUnity(ambWorld), output.UnityAmbientWorld, 27);
            QuaternionMath.Rotate(q, est.LightDirection, output.LightDirectionWorld);
            Array.Copy(est.LightColor, output.LightColor, 3);
            return output;
        }
    }
}
