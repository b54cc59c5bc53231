using Unity.Profiling;
using UnityEngine.Profiling;

namespace EnvLight
{
    /// <summary>Profiler markers around each stage (visible in the Unity Profiler's CPU timeline).</summary>
    public static class EnvLightProfiling
    {
        public static readonly ProfilerMarker Acquire = new ProfilerMarker("EnvLight.AcquireFrame");
        public static readonly ProfilerMarker Downscale = new ProfilerMarker("EnvLight.GpuDownscale");
        public static readonly ProfilerMarker ReadbackCopy = new ProfilerMarker("EnvLight.ReadbackCopy");
        public static readonly ProfilerMarker Estimate = new ProfilerMarker("EnvLight.NativeEstimate");
        public static readonly ProfilerMarker Apply = new ProfilerMarker("EnvLight.ApplyLighting");
        public static readonly ProfilerMarker PerRenderer = new ProfilerMarker("EnvLight.PerRendererSH");
    }

    /// <summary>Wraps the worker thread's native call in a profiler marker and registers the thread.</summary>
    internal sealed class ProfilerWorkerInstrumentation : IWorkerInstrumentation
    {
        public void OnThreadStart() { Profiler.BeginThreadProfiling("EnvLight", "EnvLight Estimator"); }
        public void OnThreadEnd() { Profiler.EndThreadProfiling(); }
        public void BeginProcess() { EnvLightProfiling.Estimate.Begin(); }
        public void EndProcess() { EnvLightProfiling.Estimate.End(); }
    }
}
