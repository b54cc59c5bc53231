using System;
using System.Collections.Generic;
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
    /// Pipeline per estimate (main thread never blocks):
    ///   frame source -> Graphics.Blit to 256x192 (pooled RT) -> AsyncGPUReadback RGBA32 (bottom-left origin)
    ///   -> copy into a pooled buffer -> worker thread: envlight_estimate (camera space),
    ///   envlight_sh_rotate (capture pose), envlight_sh_to_unity -> main thread: smoothing, multiplier,
    ///   blend toward the authored lighting, apply, raise estimateUpdated.
    /// At most estimatesPerSecond estimates start per second; none starts while one is in flight.
    /// Any failure (no native library, no ONNX Runtime, camera permission denied) is logged once and
    /// the authored lighting stays as it was.
    /// </summary>
    [DefaultExecutionOrder(-50)]
    [AddComponentMenu("EnvLight/EnvLight Manager")]
    public class EnvLightManager : MonoBehaviour, IEnvLightFrameSink
    {
        public enum EstimatorMethod { LibraryDefault, Cnn, Classical }

        [Header("Input")]
        [Tooltip("A component implementing IEnvLightFrameSource (TextureFrameSource, WebCamFrameSource, ARFoundationFrameSource, PassthroughCameraFrameSource).")]
        [SerializeField] MonoBehaviour m_FrameSource;
        [Tooltip("Camera whose rotation is the capture pose when the source gives none; also used for per-renderer crops. Empty = Camera.main.")]
        [SerializeField] Camera m_Camera;
        [Tooltip("Estimate at most this many times per second.")]
        [SerializeField] float m_EstimatesPerSecond = 10f;
        [Tooltip("Size the frame is downscaled to on the GPU before readback (landscape; swapped for portrait sources).")]
        [SerializeField] Vector2Int m_ReadbackSize = new Vector2Int(256, 192);

        [Header("Estimator")]
        [SerializeField] EstimatorMethod m_Method = EstimatorMethod.LibraryDefault;
        [Tooltip("Optional .onnx model, relative to StreamingAssets (empty = the model embedded in the library).")]
        [SerializeField] string m_ModelFile = "";
        [Tooltip("Horizontal field of view of the camera (degrees); used by the classical estimator.")]
        [SerializeField] float m_HorizontalFieldOfView = 75f;

        [Header("Smoothing")]
        [SerializeField] float m_SmoothingHalfLife = 0.5f;
        [Tooltip("Relative change that wakes up a settled estimate (hysteresis against flicker).")]
        [SerializeField] float m_HysteresisEnter = 0.04f;
        [Tooltip("Relative change under which a moving estimate settles.")]
        [SerializeField] float m_HysteresisExit = 0.01f;

        [Header("Apply")]
        [SerializeField] bool m_ApplyAmbient = true;
        [Tooltip("Exposure / intensity multiplier applied to everything estimated.")]
        [SerializeField] float m_IntensityMultiplier = 1f;
        [Tooltip("0 = fully estimated lighting, 1 = the scene's authored lighting.")]
        [Range(0f, 1f)] [SerializeField] float m_AuthoredBlend = 0f;
        [Tooltip("Optional directional Light driven by the dominant light (its energy is then removed from the ambient probe).")]
        [SerializeField] Light m_MainLight;

        [Header("Per-renderer lighting")]
        [Tooltip("Estimates per second shared by all EnvLightProbeTargets (one target per estimate, round robin).")]
        [SerializeField] float m_TargetEstimatesPerSecond = 5f;
        [SerializeField] Vector2Int m_TargetReadbackSize = new Vector2Int(128, 96);

        /// <summary>Raised on the main thread whenever a new estimate has been applied.</summary>
        public event Action<EnvLightEstimateEventArgs> estimateUpdated;

        static readonly List<EnvLightProbeTarget> s_Targets = new List<EnvLightProbeTarget>();

        EstimationWorker m_Worker;
        EstimatorHandle m_Handle;
        EstimatorOptions m_Options;
        readonly FrameBudget m_Budget = new FrameBudget(10f);
        readonly FrameBudget m_TargetBudget = new FrameBudget(5f);
        readonly GpuFrameDownscaler m_Downscaler = new GpuFrameDownscaler();
        readonly TemporalSmoother m_Smoother = new TemporalSmoother(27 + 6, 27);
        readonly HashSet<string> m_Logged = new HashSet<string>();
        bool m_CaptureInFlight;
        bool m_Fatal;
        int m_NextTarget;

        // authored lighting, restored on disable and blended toward
        bool m_HaveAuthored;
        AmbientMode m_AuthoredMode;
        SphericalHarmonicsL2 m_AuthoredProbe;
        Quaternion m_AuthoredLightRotation;
        Color m_AuthoredLightColor;
        float m_AuthoredLightIntensity;
        bool m_AppliedSomething;

        readonly float[] m_Vec = new float[33];
        readonly float[] m_Applied = new float[27];

        public IEnvLightFrameSource frameSource
        {
            get { return m_FrameSource as IEnvLightFrameSource; }
            set { m_FrameSource = value as MonoBehaviour; }
        }
        public float estimatesPerSecond { get { return m_EstimatesPerSecond; } set { m_EstimatesPerSecond = Mathf.Max(0f, value); } }
        public float intensityMultiplier { get { return m_IntensityMultiplier; } set { m_IntensityMultiplier = Mathf.Max(0f, value); } }
        public float authoredBlend { get { return m_AuthoredBlend; } set { m_AuthoredBlend = Mathf.Clamp01(value); } }
        public Light mainLight { get { return m_MainLight; } set { m_MainLight = value; } }
        public bool applyAmbient { get { return m_ApplyAmbient; } set { m_ApplyAmbient = value; } }

        /// <summary>The last applied estimate, or null before the first one.</summary>
        public EnvLightEstimate? currentEstimate { get; private set; }
        /// <summary>The last applied ambient SH in Unity form (copy), or null.</summary>
        public float[] currentUnitySh { get { return m_AppliedSomething ? (float[])m_Applied.Clone() : null; } }
        /// <summary>Human-readable state for the inspector.</summary>
        public string status { get; private set; }
        public bool isUsingClassicalFallback { get; private set; }
        public double lastProcessingMilliseconds { get; private set; }
        public long droppedFrames { get { return m_Worker != null ? m_Worker.DroppedJobs : 0; } }

        internal static void RegisterTarget(EnvLightProbeTarget t) { if (!s_Targets.Contains(t)) s_Targets.Add(t); }
        internal static void UnregisterTarget(EnvLightProbeTarget t) { s_Targets.Remove(t); }

        void OnEnable()
        {
            CaptureAuthoredLighting();
            m_Fatal = false;
            m_CaptureInFlight = false;
            m_Smoother.Reset();
            status = "starting";
            if (!GpuFrameDownscaler.isSupported)
                LogOnce("readback", "EnvLight: AsyncGPUReadback is not supported on this device; texture frame sources cannot be used.", LogType.Warning);
            m_Options = new EstimatorOptions
            {
                Method = m_Method == EstimatorMethod.Cnn ? EnvLightMethod.Cnn : m_Method == EstimatorMethod.Classical ? (EnvLightMethod?)EnvLightMethod.Classical : null,
                ModelPath = string.IsNullOrEmpty(m_ModelFile) ? null : System.IO.Path.Combine(Application.streamingAssetsPath, m_ModelFile),
                HorizontalFovDegrees = m_HorizontalFieldOfView,
                NativeSmoothingHalfLifeSeconds = 0f,   // smoothing happens here, in world space
                FallbackToClassical = true,
            };
            // The estimator is created lazily on the worker thread: loading ONNX Runtime and the model is the slow call.
            m_Worker = new EstimationWorker(ProcessOnWorker, new ProfilerWorkerInstrumentation());
        }

        void OnDisable()
        {
            if (m_Worker != null) { m_Worker.Dispose(); m_Worker = null; }
            if (m_Handle != null) { m_Handle.Dispose(); m_Handle = null; }
            RestoreAuthoredLighting();
            status = "disabled";
        }

        // Worker thread.
        EstimationOutput ProcessOnWorker(FrameJob job)
        {
            try
            {
                if (m_Handle == null)
                {
                    try { m_Handle = EstimatorHandle.Create(m_Options); }
                    catch (EnvLightException e) { return FatalOutput("the estimator could not be created: " + e.Message); }
                }
                // Per-frame EnvLightExceptions (bad frame etc.) propagate to the worker, which reports them as a failed output.
                var output = NativeEstimator.Process(m_Handle, job);
                if (m_Handle.CreationStatus == EnvLightStatus.OkFallback) output.UsedFallback = true;
                return output;
            }
            // A missing or mismatched library is permanent: stop estimating instead of failing at 10 Hz.
            catch (DllNotFoundException e) { return FatalOutput("the envlight native library was not found (" + e.Message + "). Check Runtime/Plugins for this platform."); }
            catch (EntryPointNotFoundException e) { return FatalOutput("the envlight native library is too old or incomplete (" + e.Message + ")."); }
            catch (BadImageFormatException e) { return FatalOutput("the envlight native library is for another CPU architecture (" + e.Message + ")."); }
        }

        static EstimationOutput FatalOutput(string message)
        {
            return new EstimationOutput { Status = (int)EnvLightStatus.Panic, Error = message, Fatal = true };
        }

        void Update()
        {
            if (m_Worker == null) return;
            EstimationOutput output;
            while (m_Worker.TryTakeResult(out output)) HandleOutput(output);
            if (m_Fatal) return;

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
                if (status.Contains("denied"))
                    LogOnce("denied:" + status, "EnvLight: " + status + "; authored lighting is kept.", LogType.Warning);
                return;
            }

            m_Budget.MaxPerSecond = m_EstimatesPerSecond;
            m_TargetBudget.MaxPerSecond = m_TargetEstimatesPerSecond;
            double now = Time.realtimeSinceStartupAsDouble;
            if (m_CaptureInFlight || m_Worker.IsBusy(0) || !m_Budget.IsDue(now)) return;

            using (EnvLightProfiling.Acquire.Auto())
            {
                m_CaptureInFlight = true;         // the sink clears it (possibly later, e.g. async CPU conversion)
                if (source.TryAcquireFrame(this)) m_Budget.Consume(now);
                else m_CaptureInFlight = false;
            }
        }

        // ---------------------------------------------------------------- IEnvLightFrameSink

        void IEnvLightFrameSink.SubmitTexture(Texture texture, EnvLightFrameInfo info)
        {
            var q = CaptureRotation(info);
            var size = GpuFrameDownscaler.ReadbackSize(texture, m_ReadbackSize);
            bool ok;
            using (EnvLightProfiling.Downscale.Auto())
            {
                ok = m_Downscaler.Request(texture, new Rect(0, 0, 1, 1), info.flipHorizontally, info.flipVertically, size.x, size.y,
                    (success, data, w, h, error) =>
                    {
                        m_CaptureInFlight = false;
                        if (!success) { LogOnce("readback-error", "EnvLight: " + error, LogType.Warning); return; }
                        SubmitJob(data, w, h, true, q, info.timestamp, 0);
                    });
            }
            if (!ok) { m_CaptureInFlight = false; return; }
            MaybeRequestTargetCrop(texture, info, q);
        }

        void IEnvLightFrameSink.SubmitPixels(NativeArray<byte> rgba, int width, int height, bool bottomLeftOrigin, EnvLightFrameInfo info)
        {
            m_CaptureInFlight = false;
            SubmitJob(rgba, width, height, bottomLeftOrigin, CaptureRotation(info), info.timestamp, 0);
        }

        void IEnvLightFrameSink.Fail(string reason)
        {
            m_CaptureInFlight = false;
            LogOnce("acquire:" + reason, "EnvLight: frame acquisition failed: " + reason, LogType.Warning);
        }

        void SubmitJob(NativeArray<byte> data, int width, int height, bool bottomLeft, Quaternion q, double timestamp, int tag)
        {
            if (m_Worker == null) return;
            int bytes = width * height * 4;
            if (!data.IsCreated || data.Length < bytes) { LogOnce("shortframe", "EnvLight: frame data shorter than width*height*4", LogType.Warning); return; }
            using (EnvLightProfiling.ReadbackCopy.Auto())
            {
                // Copy out of Unity-owned memory before the worker sees it.
                var buffer = m_Worker.RentBuffer(bytes);
                NativeArray<byte>.Copy(data, buffer, bytes);
                m_Worker.Submit(new FrameJob
                {
                    Pixels = buffer, Width = width, Height = height,
                    Origin = bottomLeft ? FrameOrigin.BottomLeft : FrameOrigin.TopLeft,
                    Qx = q.x, Qy = q.y, Qz = q.z, Qw = q.w,
                    Timestamp = timestamp, Tag = tag,
                });
            }
        }

        Camera captureCamera { get { return m_Camera != null ? m_Camera : Camera.main; } }

        /// <summary>Rotation of the image's own axes: camera rotation, then the image's clockwise rotation about forward.</summary>
        Quaternion CaptureRotation(EnvLightFrameInfo info)
        {
            Quaternion cam = Quaternion.identity;
            if (info.cameraRotation.HasValue) cam = info.cameraRotation.Value;
            else if (captureCamera != null) cam = captureCamera.transform.rotation;
            var q = QuaternionMath.ImageToWorld(new[] { cam.x, cam.y, cam.z, cam.w }, info.clockwiseRotationDegrees);
            return new Quaternion(q[0], q[1], q[2], q[3]);
        }

        // ---------------------------------------------------------------- per-renderer crops

        void MaybeRequestTargetCrop(Texture texture, EnvLightFrameInfo info, Quaternion imageRotation)
        {
            if (s_Targets.Count == 0 || !m_TargetBudget.IsDue(Time.realtimeSinceStartupAsDouble)) return;
            var cam = captureCamera;
            if (cam == null) return;
            if (info.clockwiseRotationDegrees % 360 != 0)
            {
                LogOnce("croprot", "EnvLight: per-renderer crops need an upright frame source (videoRotationAngle 0); skipped.", LogType.Warning);
                return;
            }
            for (int n = 0; n < s_Targets.Count; n++)
            {
                var t = s_Targets[(m_NextTarget + n) % s_Targets.Count];
                if (t == null || t.targetRenderer == null || !t.targetRenderer.isVisible || m_Worker.IsBusy(t.tag)) continue;
                Rect crop;
                Vector3 dirCamera;
                if (!CropForBounds(cam, t.targetRenderer.bounds, t.cropMargin, out crop, out dirCamera)) continue;
                m_NextTarget = (m_NextTarget + n + 1) % s_Targets.Count;
                m_TargetBudget.Consume(Time.realtimeSinceStartupAsDouble);
                // The crop looks along dirCamera, not along the camera's forward axis.
                var q = imageRotation * Quaternion.FromToRotation(Vector3.forward, dirCamera);
                var uv = crop;
                if (info.flipHorizontally) uv.x = 1f - uv.x - uv.width;
                if (info.flipVertically) uv.y = 1f - uv.y - uv.height;
                int tag = t.tag;
                var size = m_TargetReadbackSize;
                m_Downscaler.Request(texture, uv, info.flipHorizontally, info.flipVertically, Mathf.Max(16, size.x), Mathf.Max(16, size.y),
                    (success, data, w, h, error) => { if (success) SubmitJob(data, w, h, true, q, info.timestamp, tag); });
                return;
            }
        }

        /// <summary>Viewport rectangle around world bounds (expanded by margin, clamped) and the camera-space direction of its centre.</summary>
        static bool CropForBounds(Camera cam, Bounds b, float margin, out Rect crop, out Vector3 dirCamera)
        {
            crop = new Rect(); dirCamera = Vector3.forward;
            float xmin = float.MaxValue, ymin = float.MaxValue, xmax = float.MinValue, ymax = float.MinValue;
            for (int i = 0; i < 8; i++)
            {
                var corner = b.center + Vector3.Scale(b.extents, new Vector3((i & 1) != 0 ? 1 : -1, (i & 2) != 0 ? 1 : -1, (i & 4) != 0 ? 1 : -1));
                var v = cam.WorldToViewportPoint(corner);
                if (v.z <= cam.nearClipPlane) return false;
                xmin = Mathf.Min(xmin, v.x); xmax = Mathf.Max(xmax, v.x);
                ymin = Mathf.Min(ymin, v.y); ymax = Mathf.Max(ymax, v.y);
            }
            float cx = (xmin + xmax) * 0.5f, cy = (ymin + ymax) * 0.5f;
            float w = Mathf.Clamp((xmax - xmin) * Mathf.Max(1f, margin), 0.1f, 1f), h = Mathf.Clamp((ymax - ymin) * Mathf.Max(1f, margin), 0.1f, 1f);
            float x0 = Mathf.Clamp(cx - w * 0.5f, 0f, 1f - w), y0 = Mathf.Clamp(cy - h * 0.5f, 0f, 1f - h);
            crop = new Rect(x0, y0, w, h);
            var ray = cam.ViewportPointToRay(new Vector3(x0 + w * 0.5f, y0 + h * 0.5f, 0f));
            dirCamera = Quaternion.Inverse(cam.transform.rotation) * ray.direction;
            return true;
        }

        // ---------------------------------------------------------------- applying results

        void HandleOutput(EstimationOutput o)
        {
            if (o.Tag == 0) lastProcessingMilliseconds = o.ProcessingMilliseconds;
            if (!o.Succeeded)
            {
                if (o.Fatal)
                {
                    m_Fatal = true;
                    status = "failed: " + o.Error;
                    LogOnce("fatal", "EnvLight: " + o.Error + " Lighting estimation is off; the authored lighting is kept.", LogType.Error);
                }
                else
                {
                    LogOnce("status:" + o.Status, "EnvLight: estimate failed: " + o.Error + " (logged once; the last good lighting is kept)", LogType.Warning);
                }
                return;
            }
            if (o.UsedFallback && !isUsingClassicalFallback)
            {
                isUsingClassicalFallback = true;
                LogOnce("fallback", "EnvLight: ONNX Runtime or the model could not be loaded; using the classical (model-free) estimator.", LogType.Warning);
            }

            if (o.Tag != 0)
            {
                foreach (var t in s_Targets)
                {
                    if (t == null || t.tag != o.Tag) continue;
                    var sh = (float[])o.UnityShWorld.Clone();
                    ScaleAndBlend(sh);
                    t.ApplyEstimate(sh, o.Timestamp);
                }
                return;
            }

            using (EnvLightProfiling.Apply.Auto())
            {
                bool driveLight = m_MainLight != null;
                Array.Copy(driveLight ? o.UnityAmbientWorld : o.UnityShWorld, 0, m_Vec, 0, 27);
                Array.Copy(o.LightColor, 0, m_Vec, 27, 3);
                Array.Copy(o.LightDirectionWorld, 0, m_Vec, 30, 3);
                m_Smoother.HalfLifeSeconds = m_SmoothingHalfLife;
                m_Smoother.EnterThreshold = m_HysteresisEnter;
                m_Smoother.ExitThreshold = Mathf.Min(m_HysteresisExit, m_HysteresisEnter);
                m_Smoother.Update(m_Vec, o.Timestamp);
                var v = m_Smoother.Current;

                var composed = LightingComposer.Compose(v, m_IntensityMultiplier,
                    m_HaveAuthored ? UnityShConversion.ToArray(m_AuthoredProbe) : null, m_AuthoredBlend);
                Array.Copy(composed.AmbientUnitySh, m_Applied, 27);
                var probe = UnityShConversion.ToSphericalHarmonics(m_Applied);
                if (m_ApplyAmbient)
                {
                    RenderSettings.ambientMode = AmbientMode.Skybox;
                    RenderSettings.ambientProbe = probe;
                }
                m_AppliedSomething = true;

                var estimate = new EnvLightEstimate
                {
                    ambientSphericalHarmonics = probe,
                    timestamp = o.Timestamp,
                    usedClassicalFallback = o.UsedFallback,
                    averageBrightness = composed.AverageBrightness,
                };
                if (composed.HasColorCorrection)
                    estimate.colorCorrection = new Color(composed.ColorCorrection[0], composed.ColorCorrection[1], composed.ColorCorrection[2], 1f);
                if (composed.HasMainLight)
                {
                    var d = composed.MainLightTravelDirection;
                    var travel = new Vector3(d[0], d[1], d[2]);
                    var color = new Color(composed.MainLightColor[0], composed.MainLightColor[1], composed.MainLightColor[2], 1f);
                    estimate.mainLightDirection = travel;
                    estimate.mainLightColor = color;
                    estimate.mainLightIntensity = composed.MainLightIntensity;
                    if (m_MainLight != null) ApplyMainLight(travel, color, composed.MainLightIntensity);
                }
                currentEstimate = estimate;
                status = isUsingClassicalFallback ? "running (classical fallback)" : "running";
                var handler = estimateUpdated;
                if (handler != null) handler(new EnvLightEstimateEventArgs { estimate = estimate, processingMilliseconds = o.ProcessingMilliseconds });
            }
        }

        void ScaleAndBlend(float[] sh)
        {
            ShPacking.Scale(sh, m_IntensityMultiplier);
            if (m_AuthoredBlend > 0f && m_HaveAuthored)
                ShPacking.Lerp(sh, UnityShConversion.ToArray(m_AuthoredProbe), m_AuthoredBlend, sh);
        }

        void ApplyMainLight(Vector3 travel, Color color, float intensity)
        {
            var rot = Quaternion.LookRotation(travel);
            if (m_AuthoredBlend > 0f)
            {
                rot = Quaternion.Slerp(rot, m_AuthoredLightRotation, m_AuthoredBlend);
                color = Color.Lerp(color, m_AuthoredLightColor, m_AuthoredBlend);
                intensity = Mathf.Lerp(intensity, m_AuthoredLightIntensity, m_AuthoredBlend);
            }
            m_MainLight.transform.rotation = rot;
            m_MainLight.color = color;
            m_MainLight.intensity = intensity;
        }

        void CaptureAuthoredLighting()
        {
            m_AuthoredMode = RenderSettings.ambientMode;
            m_AuthoredProbe = RenderSettings.ambientProbe;
            if (m_MainLight != null)
            {
                m_AuthoredLightRotation = m_MainLight.transform.rotation;
                m_AuthoredLightColor = m_MainLight.color;
                m_AuthoredLightIntensity = m_MainLight.intensity;
            }
            m_HaveAuthored = true;
            m_AppliedSomething = false;
        }

        void RestoreAuthoredLighting()
        {
            if (!m_HaveAuthored || !m_AppliedSomething) return;
            if (m_ApplyAmbient)
            {
                RenderSettings.ambientMode = m_AuthoredMode;
                RenderSettings.ambientProbe = m_AuthoredProbe;
            }
            if (m_MainLight != null)
            {
                m_MainLight.transform.rotation = m_AuthoredLightRotation;
                m_MainLight.color = m_AuthoredLightColor;
                m_MainLight.intensity = m_AuthoredLightIntensity;
            }
            m_AppliedSomething = false;
            currentEstimate = null;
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
