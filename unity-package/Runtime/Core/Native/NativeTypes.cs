// 1:1 blittable mirrors of the structs and constants in include/envlight.h (generated from
// src/ffi.rs). Field order, types and sizes must match the header exactly; NativeLayoutTests
// checks the sizes and offsets against the C ABI.
using System;
using System.Runtime.InteropServices;

namespace EnvLight
{
    /// <summary>envlight_status values (int32_t). 0 = OK, positive = success with a note, negative = error.</summary>
    public enum EnvLightStatus
    {
        Ok = 0,
        OkFallback = 1,
        NullPointer = -1,
        InvalidArgument = -2,
        InvalidSize = -3,
        InvalidStride = -4,
        SizeOverflow = -5,
        BufferTooSmall = -6,
        NonFinite = -7,
        RuntimeNotFound = -8,
        RuntimeIncompatible = -9,
        ModelInvalid = -10,
        Inference = -11,
        InvalidHandle = -12,
        Io = -13,
        Panic = -14,
        NoProbe = -15,
    }

    /// <summary>ENVLIGHT_METHOD_* (envlight_config.method).</summary>
    public enum EnvLightMethod : uint
    {
        Cnn = 0,
        Classical = 1,
    }

    /// <summary>ENVLIGHT_FORMAT_* (envlight_frame.format).</summary>
    public enum EnvLightPixelFormat : uint
    {
        Rgba8 = 0,
        Bgra8 = 1,
        Rgb8 = 2,
    }

    /// <summary>ENVLIGHT_ORIGIN_* (envlight_frame.origin).</summary>
    public enum EnvLightOrigin : uint
    {
        TopLeft = 0,
        BottomLeft = 1,
    }

    /// <summary>ENVLIGHT_ENCODING_* (envlight_frame.encoding).</summary>
    public enum EnvLightEncoding : uint
    {
        Srgb = 0,
        Linear = 1,
    }

    /// <summary>
    /// envlight_config. Always start from <see cref="Native.envlight_config_default"/> so fields
    /// added later keep their defaults. The two string fields are UTF-8, NUL-terminated, borrowed
    /// only during envlight_estimator_new (see <see cref="EstimatorHandle.Create"/>).
    /// </summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct envlight_config
    {
        public uint method;
        public IntPtr model_path;
        public IntPtr runtime_path;
        public uint intra_op_threads;
        public float hfov_deg;
        public float smoothing_half_life_s;
        public uint dering;
        public uint fallback_to_classical;
        public float hysteresis_enter;
        public float hysteresis_exit;
        /// <summary>1 = fuse oriented frames into the world-space probe (default), 0 = per frame.</summary>
        public uint world_probe;
        public uint runtime_search_system;
    }

    /// <summary>envlight_frame: a frame descriptor; the pixels are borrowed for the call only.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct envlight_frame
    {
        public IntPtr data;
        public UIntPtr data_len;
        public uint width;
        public uint height;
        /// <summary>Bytes from one row to the next; 0 = tightly packed.</summary>
        public UIntPtr stride_bytes;
        public uint format;
        public uint origin;
        public uint encoding;
        /// <summary>Relative exposure (pixel = radiance × exposure); 0 = unknown, estimated.</summary>
        public float exposure;
    }

    /// <summary>envlight_result: SH arrays follow the SH contract (sh[c*9+i], radiance, Unity axes).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public unsafe struct envlight_result
    {
        public fixed float sh_camera[27];
        public fixed float sh_world[27];
        public fixed float light_direction[3];
        public fixed float light_color[3];
        public fixed float ambient_world[27];
        public uint used_fallback;
        /// <summary>Fraction of the sphere the world probe has seen (0 when estimated alone).</summary>
        public float coverage;
        /// <summary>Frames fused into the world probe since it last started (0 when alone).</summary>
        public uint frames_fused;
    }
}
