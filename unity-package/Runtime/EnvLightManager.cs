using System;
using System.Collections;
using System.Collections.Generic;
using System.Threading;
using Unity.Collections;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// Estimates the real room's lighting from camera frames and applies it to the scene:
    /// RenderSettings.ambientProbe (AmbientMode.Skybox), optionally a main directional Light, and
    /// optionally per-renderer SH for <see cref="EnvLightProbeTarget"/>s.
    ///
    /// Pipeline per estimate (the main thread never blocks):
    ///   frame source -> GPU box-pyramid downscale in linear light (aspect kept) -> AsyncGPUReadback RGBA32
    ///   -> copy into a pooled job -> worker thread: envlight_estimate WITH the capture orientation,
    ///   timestamp and exposure (the native library fuses the frame into its world-space light probe,
    ///   smooths in world space, applies the hysteresis, extracts the main light)
    ///   -> envlight_sh_to_unity -> main thread: multiplier, blend toward the authored lighting, apply,
    ///   raise estimateUpdated.
    /// Only one manager is active at a time (the first enabled); the others wait and log why.
    /// Any failure (no native library, camera permission denied) is logged once and the authored
    /// lighting stays as it was; without ONNX Runtime or the model the classical estimator runs, with a
    /// warning (once) and EnvLightEstimate.usedClassicalFallback set.
    /// Threading: Unity calls it on the main thread; the frame-sink methods must be called there too
    /// (a call from another thread is refused and logged).
    /// </summary>
    [DefaultExecutionOrder(-50)]
    [DisallowMultipleComponent]
    [AddComponentMenu("EnvLight/EnvLight Manager")]
    public partial class EnvLightManager : MonoBehaviour, IEnvLightFrameSink, IReadbackReceiver
    {
        public enum EstimatorMethod { LibraryDefault, Cnn, Classical }

        [Header("Input")]
        [Tooltip("A component implementing IEnvLightFrameSource (TextureFrameSource, WebCamFrameSource, ARFoundationFrameSource, PassthroughCameraFrameSource).")]
        [SerializeField] MonoBehaviour m_FrameSource;
        [Tooltip("Camera whose pose is the capture pose when the source gives none. Empty = Camera.main.")]
        [SerializeField] Camera m_Camera;
        [Tooltip("Estimate at most this many times per second.")]
        [SerializeField] float m_EstimatesPerSecond = 10f;
        [Tooltip("Long side of the frame after the GPU downscale (the aspect of the source is kept).")]
        [SerializeField] int m_ReadbackMaxSide = 256;

        [Header("Estimator")]
        [SerializeField] EstimatorMethod m_Method = EstimatorMethod.LibraryDefault;
        [Tooltip("Optional .onnx model, relative to StreamingAssets (empty = the model embedded in the library). On Android it is copied to the app's cache folder first.")]
        [SerializeField] string m_ModelFile = "";
        [Tooltip("Horizontal field of view of the camera (degrees), for the classical estimator and per-object crops, when the source reports no intrinsics.")]
        [SerializeField] float m_HorizontalFieldOfView = 75f;
        [Tooltip("Use the field of view of the source's camera intrinsics when it reports them (Quest passthrough).")]
        [SerializeField] bool m_FieldOfViewFromSource = true;

        [Header("Smoothing")]
        [Tooltip("Half-life (s) of the native world-space smoothing.")]
        [SerializeField] float m_SmoothingHalfLife = 0.5f;
        [Tooltip("Relative change that wakes up a settled estimate (the native library's hysteresis against flicker; 0 = off). Changing it restarts the estimator.")]
        [SerializeField] float m_HysteresisEnter = 0.04f;
        [Tooltip("Relative change per update under which a moving estimate settles (at most Hysteresis Enter).")]
        [SerializeField] float m_HysteresisExit = 0.01f;
        [Tooltip("Fuse every frame into the native world-space light probe (the estimate improves as the camera looks around). Off = every frame is estimated alone. Changing it restarts the estimator.")]
        [SerializeField] bool m_WorldProbe = true;

        [Header("Apply")]
        [SerializeField] bool m_ApplyAmbient = true;
        [Tooltip("Exposure / intensity multiplier applied to everything estimated.")]
        [SerializeField] float m_IntensityMultiplier = 1f;
        [Tooltip("0 = fully estimated lighting, 1 = the scene's authored lighting.")]
        [Range(0f, 1f)] [SerializeField] float m_AuthoredBlend = 0f;
        [Tooltip("Optional directional Light driven by the dominant light (its energy is then removed from the ambient probe and from per-renderer SH).")]
        [SerializeField] Light m_MainLight;

        [Header("Per-renderer lighting")]
        [Tooltip("Estimates per second shared by all EnvLightProbeTargets (one target per estimate, round robin).")]
        [SerializeField] float m_TargetEstimatesPerSecond = 5f;
        [Tooltip("Long side of a per-renderer crop after the downscale.")]
        [SerializeField] int m_TargetReadbackMaxSide = 128;
        [Tooltip("Horizontal field of view (degrees) of per-renderer crops; the targets' estimators assume it.")]
        [SerializeField] float m_CropFieldOfView = 40f;

        /// <summary>Raised on the main thread whenever a new estimate has been applied.</summary>
        public event Action<EnvLightEstimateEventArgs> estimateUpdated;

        static readonly List<EnvLightProbeTarget> s_Targets = new List<EnvLightProbeTarget>();
        static EnvLightManager s_Active;

        const double CaptureTimeoutSeconds = 2.0;

        EstimationWorker m_Worker;
        EstimatorOptions m_Options;
        readonly FrameBudget m_Budget = new FrameBudget(10f);
        readonly FrameBudget m_TargetBudget = new FrameBudget(5f);
        readonly GpuFrameDownscaler m_Downscaler = new GpuFrameDownscaler();
        readonly InFlightGuard m_Capture = new InFlightGuard();
        readonly RateMeter m_Rate = new RateMeter();
        readonly SceneLighting m_Lighting = new SceneLighting();
        readonly ComposedLighting m_Composed = new ComposedLighting();
        readonly HashSet<string> m_Logged = new HashSet<string>();
        bool m_IsActive;
        bool m_Fatal;
        bool m_ModelReady;
        string m_ModelPath;
        string m_RuntimePath;
        string m_RuntimeHint;
        int m_MainThread;
        float m_SourceFov = float.NaN;
        Coroutine m_ModelCopy;

        /// <summary>The manager that currently drives the scene lighting, or null.</summary>
        public static EnvLightManager active { get { return s_Active; } }

        public IEnvLightFrameSource frameSource
        {
            get { return m_FrameSource as IEnvLightFrameSource; }
            set { m_FrameSource = value as MonoBehaviour; }
        }
        public Camera captureCamera { get { return m_Camera != null ? m_Camera : Camera.main; } set { m_Camera = value; } }
        public float estimatesPerSecond { get { return m_EstimatesPerSecond; } set { m_EstimatesPerSecond = Mathf.Max(0f, value); } }
        public float intensityMultiplier { get { return m_IntensityMultiplier; } set { m_IntensityMultiplier = Mathf.Max(0f, value); } }
        public float authoredBlend { get { return m_AuthoredBlend; } set { m_AuthoredBlend = Mathf.Clamp01(value); } }
        public float smoothingHalfLife { get { return m_SmoothingHalfLife; } set { m_SmoothingHalfLife = Mathf.Max(0f, value); } }
        public float hysteresisEnter { get { return m_HysteresisEnter; } set { m_HysteresisEnter = Mathf.Max(0f, value); } }
        public float hysteresisExit { get { return m_HysteresisExit; } set { m_HysteresisExit = Mathf.Max(0f, value); } }
        /// <summary>Fuse frames into the native world-space light probe (EstimatorOptions.WorldProbe). Changing it restarts the estimator.</summary>
        public bool worldProbe { get { return m_WorldProbe; } set { m_WorldProbe = value; } }
        public EstimatorMethod method { get { return m_Method; } set { m_Method = value; } }
        public string modelFile { get { return m_ModelFile; } set { m_ModelFile = value ?? ""; } }
        public float horizontalFieldOfView { get { return m_HorizontalFieldOfView; } set { m_HorizontalFieldOfView = value; } }
        public float cropFieldOfView { get { return m_CropFieldOfView; } set { m_CropFieldOfView = Mathf.Clamp(value, 5f, 150f); } }

        /// <summary>
        /// The driven directional Light. Assigning another one gives the previous light back its authored
        /// state and captures the new light's, so disabling the manager later restores the right values.
        /// </summary>
        public Light mainLight
        {
            get { return m_MainLight; }
            set
            {
                m_MainLight = value;
                if (m_IsActive) m_Lighting.SetLight(value);
            }
        }

        /// <summary>Turning this off at run time restores the authored ambient at once.</summary>
        public bool applyAmbient
        {
            get { return m_ApplyAmbient; }
            set
            {
                m_ApplyAmbient = value;
                if (!value) m_Lighting.RestoreAmbient();
            }
        }

        /// <summary>The last applied estimate, or null before the first one.</summary>
        public EnvLightEstimate? currentEstimate { get; private set; }
        /// <summary>The last applied ambient SH in Unity form (copy), or null.</summary>
        public float[] currentUnitySh { get { return currentEstimate.HasValue ? (float[])m_Composed.AmbientUnitySh.Clone() : null; } }
        /// <summary>Human-readable state for the inspector and the debug overlay.</summary>
        public string status { get; private set; }
        public bool isActiveManager { get { return m_IsActive; } }
        public bool isUsingClassicalFallback { get; private set; }
        public double lastProcessingMilliseconds { get; private set; }
        public long droppedFrames { get { return m_Worker != null ? m_Worker.DroppedJobs : 0; } }
        /// <summary>Global estimates applied per second (last two seconds).</summary>
        public float measuredEstimatesPerSecond { get { return m_Rate.PerSecond(Time.realtimeSinceStartupAsDouble); } }
        /// <summary>Fraction of the sphere the native world probe has seen (0..1); null before the first estimate or with the world probe off.</summary>
        public float? worldProbeCoverage { get; private set; }
        /// <summary>Frames fused into the native world probe since it last (re)started; null before the first estimate or with the world probe off.</summary>
        public long? worldProbeFramesFused { get; private set; }
        /// <summary>
        /// The absolute ONNX Runtime path handed to the native library (envlight_config.runtime_path): on Android the
        /// app's native library directory + libonnxruntime.so; null elsewhere (the library then looks next to itself).
        /// </summary>
        public string onnxRuntimePath { get { return m_RuntimePath; } }
        /// <summary>The long side frames are downscaled to before estimation (CPU frame sources convert straight to it).</summary>
        public int readbackMaxSide { get { return m_ReadbackMaxSide; } set { m_ReadbackMaxSide = Mathf.Max(DownscalePlan.MinSide, value); } }
        /// <summary>The horizontal field of view the global estimator uses now (degrees).</summary>
        public float effectiveFieldOfView { get { return m_Options != null ? m_Options.HorizontalFovDegrees : m_HorizontalFieldOfView; } }

        internal static void RegisterTarget(EnvLightProbeTarget t) { if (!s_Targets.Contains(t)) s_Targets.Add(t); }

        internal static void UnregisterTarget(EnvLightProbeTarget t)
        {
            s_Targets.Remove(t);
            if (s_Active != null && s_Active.m_Worker != null) s_Active.m_Worker.ReleaseTag(t.jobTag);   // its native stream is freed on the worker
        }

        // Enter Play Mode without a domain reload keeps statics: start every play session clean.
        [RuntimeInitializeOnLoadMethod(RuntimeInitializeLoadType.SubsystemRegistration)]
        static void ResetStatics()
        {
            s_Active = null;
            s_Targets.Clear();
        }

        void OnEnable()
        {
            m_MainThread = Thread.CurrentThread.ManagedThreadId;
            status = "starting";
            if (s_Active != null && s_Active != this)
            {
                status = "inactive: another EnvLightManager ('" + s_Active.name + "') drives the lighting";
                LogOnce("second", "EnvLight: more than one EnvLightManager is enabled; only '" + s_Active.name + "' drives the lighting, '" + name + "' waits until it is disabled.", LogType.Error);
                return;
            }
            Activate();
        }

        void OnDisable()
        {
            if (m_IsActive) Deactivate();
            status = "disabled";
        }

        void Activate()
        {
            s_Active = this;
            m_IsActive = true;
            m_Fatal = false;
            m_Capture.End();
            m_Budget.Reset();
            m_TargetBudget.Reset();
            m_SourceFov = float.NaN;
            currentEstimate = null;
            worldProbeCoverage = null;
            worldProbeFramesFused = null;
            m_MainThread = Thread.CurrentThread.ManagedThreadId;
            m_Lighting.CaptureAmbient();
            m_Lighting.SetLight(m_MainLight);
            if (!GpuFrameDownscaler.isSupported)
                LogOnce("readback", "EnvLight: AsyncGPUReadback is not supported on this device; texture frame sources cannot be used.", LogType.Warning);
            ResolveRuntimePath();
            ResolveModelPath();
            m_Options = BuildOptions(m_HorizontalFieldOfView);
            // Estimators are created lazily on the worker thread (loading ONNX Runtime and the model is the slow call)
            // and freed there too; the main thread never touches a native handle.
            m_Worker = new EstimationWorker(new EstimatorPool(), new ProfilerWorkerInstrumentation());
        }

        void Deactivate()
        {
            if (m_Worker != null) { m_Worker.Dispose(); m_Worker = null; }   // returns at once; the worker frees its handles
            if (m_ModelCopy != null) { StopCoroutine(m_ModelCopy); m_ModelCopy = null; }
            m_Downscaler.Release();
            for (int i = 0; i < s_Targets.Count; i++) if (s_Targets[i] != null) s_Targets[i].Restore();
            m_Lighting.RestoreAll();
            m_Lighting.SetLight(null);          // the next activation captures the light's state afresh
            ReleaseReflections();
            currentEstimate = null;
            m_IsActive = false;
            if (s_Active == this) s_Active = null;
        }

        EstimatorOptions BuildOptions(float hfov)
        {
            return new EstimatorOptions
            {
                Method = m_Method == EstimatorMethod.Cnn ? EnvLightMethod.Cnn : m_Method == EstimatorMethod.Classical ? (EnvLightMethod?)EnvLightMethod.Classical : null,
                ModelPath = m_ModelPath,
                RuntimePath = m_RuntimePath,
                HorizontalFovDegrees = Mathf.Clamp(hfov, 5f, 170f),
                SmoothingHalfLifeSeconds = Mathf.Max(0f, m_SmoothingHalfLife),
                FallbackToClassical = true,
                WorldProbe = m_WorldProbe,
                HysteresisEnter = HysteresisEnterValue(),
                HysteresisExit = HysteresisExitValue(),
            };
        }

        // The native config needs finite 0 <= exit <= enter (else envlight_estimator_new fails).
        float HysteresisEnterValue() { return float.IsNaN(m_HysteresisEnter) || float.IsInfinity(m_HysteresisEnter) ? 0f : Mathf.Max(0f, m_HysteresisEnter); }
        float HysteresisExitValue() { return float.IsNaN(m_HysteresisExit) || float.IsInfinity(m_HysteresisExit) ? 0f : Mathf.Clamp(m_HysteresisExit, 0f, HysteresisEnterValue()); }

        /// <summary>A new options object when a setting changed (the worker then recreates the estimator); else the same one.</summary>
        EstimatorOptions CurrentOptions()
        {
            float hfov = m_FieldOfViewFromSource && !float.IsNaN(m_SourceFov) ? m_SourceFov : m_HorizontalFieldOfView;
            var o = m_Options;
            if (o == null || Mathf.Abs(o.HorizontalFovDegrees - Mathf.Clamp(hfov, 5f, 170f)) > 0.25f || o.SmoothingHalfLifeSeconds != Mathf.Max(0f, m_SmoothingHalfLife)
                || o.ModelPath != m_ModelPath || o.RuntimePath != m_RuntimePath || o.WorldProbe != m_WorldProbe
                || o.HysteresisEnter != HysteresisEnterValue() || o.HysteresisExit != HysteresisExitValue())
                m_Options = BuildOptions(hfov);
            return m_Options;
        }

        /// <summary>
        /// On Android, the absolute path of ONNX Runtime in the app's native library directory
        /// (ApplicationInfo.nativeLibraryDir): "next to envlight's library" cannot be found there when the
        /// libraries are mapped straight from the APK, so the runtime path is given explicitly. A missing file
        /// is reported now, once, with the reason (native libraries not extracted), not after a silent fallback.
        /// </summary>
        void ResolveRuntimePath()
        {
            m_RuntimePath = null;
            m_RuntimeHint = null;
            if (Application.platform != RuntimePlatform.Android) return;
            string dir = AndroidNativeLibraries.NativeLibraryDir();
            if (string.IsNullOrEmpty(dir)) dir = OnnxRuntimeLocation.NativeLibraryDirFromApk(Application.dataPath);
            m_RuntimePath = OnnxRuntimeLocation.AndroidRuntimePath(dir);
            m_RuntimeHint = OnnxRuntimeLocation.AndroidMissingRuntimeHint(m_RuntimePath, m_RuntimePath != null && System.IO.File.Exists(m_RuntimePath));
            if (m_RuntimeHint != null) LogOnce("runtime-missing", "EnvLight: " + m_RuntimeHint, LogType.Warning);
        }

        void ResolveModelPath()
        {
            m_ModelPath = null;
            m_ModelReady = true;
            if (string.IsNullOrEmpty(m_ModelFile)) return;
            ModelSourcePlan plan;
            try { plan = ModelLocation.Plan(Application.streamingAssetsPath, m_ModelFile, Application.temporaryCachePath); }
            catch (ArgumentException e)
            {
                LogOnce("modelpath", "EnvLight: " + e.Message + "; using the model embedded in the library.", LogType.Error);
                return;
            }
            if (plan.NeedsCopy)
            {
                m_ModelReady = false;
                status = "copying the model out of the app package";
                m_ModelCopy = StartCoroutine(CopyModel(plan));
                return;
            }
            if (!System.IO.File.Exists(plan.NativePath))
            {
                LogOnce("nomodel", "EnvLight: model file not found: " + plan.NativePath + "; using the model embedded in the library.", LogType.Error);
                return;
            }
            m_ModelPath = plan.NativePath;
        }

        IEnumerator CopyModel(ModelSourcePlan plan)
        {
            string error = null;
            byte[] bytes = null;
            yield return ModelFile.Download(plan.Source, (b, e) => { bytes = b; error = e; });
            if (bytes != null && error == null)
            {
                try
                {
                    ModelLocation.WriteAtomically(plan.NativePath, bytes);
                    m_ModelPath = plan.NativePath;
                }
                catch (Exception e) { error = e.Message; }
            }
            if (m_ModelPath == null)
                LogOnce("modelcopy", "EnvLight: could not copy the model " + plan.Source + " to " + plan.NativePath + " (" + error + "); using the model embedded in the library.", LogType.Error);
            m_ModelReady = true;
            m_ModelCopy = null;
        }

        void Update()
        {
            if (!m_IsActive)
            {
                if (s_Active == null && isActiveAndEnabled) Activate();   // the active manager went away: take over
                else return;
            }
            // Inspector edits bypass the property setters.
            if (!m_ApplyAmbient) m_Lighting.RestoreAmbient();
            if (!ReferenceEquals(m_Lighting.light, m_MainLight)) m_Lighting.SetLight(m_MainLight);

            EstimationOutput output;
            while (m_Worker != null && m_Worker.TryTakeResult(out output))
            {
                try { HandleOutput(output); }
                finally { if (m_Worker != null) m_Worker.Recycle(output); }
            }
            if (m_Fatal || m_Worker == null) return;
            if (!m_ModelReady) return;

            var source = frameSource;
            if (source == null)
            {
                status = "no frame source";
                LogOnce("nosource", "EnvLight: no frame source assigned (a component implementing IEnvLightFrameSource); authored lighting is kept.", LogType.Warning);
                return;
            }
            if (!source.isAvailable)
            {
                status = source.unavailableReason ?? "frame source unavailable";
                if (status.IndexOf("denied", StringComparison.Ordinal) >= 0 && !m_Logged.Contains(status))
                    LogOnce(status, "EnvLight: " + status + "; authored lighting is kept.", LogType.Warning);
                return;
            }

            double now = Time.realtimeSinceStartupAsDouble;
            if (m_Capture.ExpireIfStuck(now, CaptureTimeoutSeconds))
                LogOnce("stuck", "EnvLight: a frame capture did not complete within " + CaptureTimeoutSeconds + " s (readback or conversion lost); capturing again.", LogType.Warning);
            m_Budget.MaxPerSecond = m_EstimatesPerSecond;
            m_TargetBudget.MaxPerSecond = m_TargetEstimatesPerSecond;
            if (m_Capture.IsBusy || m_Worker.IsBusy(0) || !m_Budget.IsDue(now)) return;

            using (EnvLightProfiling.Acquire.Auto())
            {
                m_Capture.TryBegin(now);          // the sink ends it (possibly later: async readback / CPU conversion)
                bool started = false;
                try { started = source.TryAcquireFrame(this); }
                catch (Exception e)
                {
                    LogOnce("acquire-throw:" + e.GetType().Name, "EnvLight: the frame source threw " + e.GetType().Name + ": " + e.Message + " (logged once; capturing again next time)", LogType.Warning);
                }
                if (started) m_Budget.Consume(now);
                else m_Capture.End();
            }
        }

        // ---------------------------------------------------------------- IEnvLightFrameSink

        int IEnvLightFrameSink.maxFrameSide { get { return Mathf.Max(DownscalePlan.MinSide, m_ReadbackMaxSide); } }

        /// <summary>The sink is main-thread only (Unity objects, the capture guard): a call from elsewhere is refused, once logged.</summary>
        bool OnMainThread(string method)
        {
            if (Thread.CurrentThread.ManagedThreadId == m_MainThread) return true;
            LogOnce("thread:" + method, "EnvLight: IEnvLightFrameSink." + method + " was called from a worker thread; frame sources must call it on the main thread (the frame is dropped).", LogType.Error);
            return false;
        }

        void IEnvLightFrameSink.SubmitTexture(Texture texture, EnvLightFrameInfo info)
        {
            if (!OnMainThread("SubmitTexture")) return;
            if (m_Worker == null || texture == null) { m_Capture.End(); return; }
            NoteIntrinsics(info);
            var ctx = new FrameContext { tag = 0, rotation = ImageRotation(info), timestamp = info.timestamp, exposure = SanitizedExposure(info.exposure) };
            bool ok;
            using (EnvLightProfiling.Downscale.Auto())
                ok = m_Downscaler.Request(texture, new Rect(0, 0, 1, 1), info.flipHorizontally, info.flipVertically, m_ReadbackMaxSide, ctx, this);
            if (m_Downscaler.fallbackReason != null)
                LogOnce("linear-downscale", "EnvLight: " + m_Downscaler.fallbackReason + "; frames are read back at full size and filtered by the native library (slower).", LogType.Warning);
            if (!ok) { m_Capture.End(); return; }
            MaybeRequestTargetCrop(texture, info);
        }

        void IEnvLightFrameSink.SubmitPixels(NativeArray<byte> rgba, int width, int height, bool bottomLeftOrigin, EnvLightFrameInfo info)
        {
            if (!OnMainThread("SubmitPixels")) return;
            m_Capture.End();
            NoteIntrinsics(info);
            var ctx = new FrameContext { tag = 0, rotation = ImageRotation(info), timestamp = info.timestamp, exposure = SanitizedExposure(info.exposure) };
            SubmitJob(rgba, width, height, bottomLeftOrigin, ctx);
        }

        void IEnvLightFrameSink.Fail(string reason)
        {
            if (!OnMainThread("Fail")) return;
            m_Capture.End();
            LogOnce("acquire:" + reason, "EnvLight: frame acquisition failed: " + reason, LogType.Warning);
        }

        void IReadbackReceiver.OnReadback(FrameContext ctx, bool success, NativeArray<byte> data, int width, int height, string error)
        {
            if (ctx.tag == 0) m_Capture.End();
            if (!success) { LogOnce("readback-error", "EnvLight: " + error, LogType.Warning); return; }
            SubmitJob(data, width, height, true, ctx);
        }

        void NoteIntrinsics(EnvLightFrameInfo info)
        {
            if (info.intrinsics.HasValue && info.intrinsics.Value.ToPinhole().IsValid) m_SourceFov = info.intrinsics.Value.horizontalFieldOfView;
        }

        void SubmitJob(NativeArray<byte> data, int width, int height, bool bottomLeft, FrameContext ctx)
        {
            if (m_Worker == null) return;
            int bytes = width * height * 4;
            if (width < DownscalePlan.MinSide || height < DownscalePlan.MinSide || !data.IsCreated || data.Length < bytes)
            {
                LogOnce("shortframe", "EnvLight: frame data missing, too small or shorter than width*height*4; frame skipped.", LogType.Warning);
                return;
            }
            var options = ctx.tag == 0 ? CurrentOptions() : TargetOptions(ctx.tag);
            if (options == null) return;             // the target went away meanwhile
            using (EnvLightProfiling.ReadbackCopy.Auto())
            {
                // Copy out of Unity-owned memory before the worker sees it.
                var job = m_Worker.RentJob(bytes);
                NativeArray<byte>.Copy(data, job.Pixels, bytes);
                job.Width = width; job.Height = height;
                job.Origin = bottomLeft ? FrameOrigin.BottomLeft : FrameOrigin.TopLeft;
                job.Encoding = EnvLightEncoding.Srgb;
                job.Qx = ctx.rotation.x; job.Qy = ctx.rotation.y; job.Qz = ctx.rotation.z; job.Qw = ctx.rotation.w;
                job.Timestamp = ctx.timestamp;
                job.Exposure = ctx.exposure;
                job.Tag = ctx.tag;
                job.Options = options;
                job.CubemapFaceSize = ctx.tag == 0 ? NextReflectionFaceSize() : 0;
                m_Worker.Submit(job);
            }
        }

        /// <summary>A frame source's exposure as envlight_frame.exposure takes it: finite and positive, else 0 (unknown).</summary>
        static float SanitizedExposure(float e) { return e > 0f && !float.IsInfinity(e) ? e : 0f; }

        /// <summary>The capture pose when the source gives none: the manager's camera at acquisition.</summary>
        Quaternion CameraRotation(EnvLightFrameInfo info)
        {
            if (info.cameraRotation.HasValue) return info.cameraRotation.Value;
            var cam = captureCamera;
            return cam != null ? cam.transform.rotation : Quaternion.identity;
        }

        /// <summary>Rotation of the image's own axes, handed to envlight_estimate (camera-to-world, Unity axes).</summary>
        Quaternion ImageRotation(EnvLightFrameInfo info)
        {
            return CapturePose.ImageToWorld(CameraRotation(info), info.rotationOffset, info.clockwiseRotationDegrees);
        }

        void LogOnce(string key, string message, LogType type)
        {
            if (!m_Logged.Add(key)) return;
            if (type == LogType.Error) Debug.LogError(message, this);
            else if (type == LogType.Warning) Debug.LogWarning(message, this);
            else Debug.Log(message, this);
        }
    }
}
