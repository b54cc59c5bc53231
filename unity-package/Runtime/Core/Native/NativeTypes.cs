// 1:1 blittable mirrors of the structs and constants in include/envlight.h (generated from
// src/ffi/). Field order, types and sizes must match the header exactly; NativeLayoutTests
// checks the sizes and offsets against the C ABI. Each struct begins with struct_size, which the
// library reads to know how much of the struct this mirror has: create them with Sized() (the C
// header's ENVLIGHT_*_INIT), never with a bare `new` or `default`.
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

    /// <summary>ENVLIGHT_CUBEMAP_* (the format argument of envlight_estimator_cubemap / envlight_cubemap_size).</summary>
    public enum EnvLightCubemapFormat : uint
    {
        /// <summary>RGBA half floats, 8 bytes a texel (TextureFormat.RGBAHalf).</summary>
        Rgba16F = 0,
        /// <summary>RGBA 32-bit floats, 16 bytes a texel (TextureFormat.RGBAFloat).</summary>
        Rgba32F = 1,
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

    /// <summary>The C ABI's version this mirror was written for (ENVLIGHT_VERSION_* in the header).</summary>
    public static class EnvLightAbi
    {
        public const int VersionMajor = 1;
        public const int VersionMinor = 2;
        public const int VersionPatch = 5;

        /// <summary>sizeof(T) of a mirror: the struct_size the library must be told.</summary>
        public static uint SizeOf<T>() where T : struct { return (uint)Marshal.SizeOf(typeof(T)); }
    }

    /// <summary>
    /// envlight_config. Start from <see cref="Sized"/> and <see cref="Native.envlight_config_default"/>
    /// so fields added later keep their defaults. The two string fields are UTF-8, NUL-terminated,
    /// borrowed only during envlight_estimator_new (see <see cref="EstimatorHandle.Create"/>).
    /// </summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct envlight_config
    {
        /// <summary>sizeof(envlight_config) as this mirror declares it; set by <see cref="Sized"/>.</summary>
        public uint struct_size;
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
        /// <summary>Unused: the tail padding of the 1.0 and 1.1 struct (ignored by the library; since 1.2).</summary>
        public uint reserved0;
        /// <summary>1 = with world_probe, the CNN on every oriented frame; 0 = on the probe's schedule (default, since 1.2).</summary>
        public uint cnn_every_frame;

        /// <summary>All zero but struct_size (ENVLIGHT_CONFIG_INIT).</summary>
        public static envlight_config Sized() { return new envlight_config { struct_size = EnvLightAbi.SizeOf<envlight_config>() }; }
    }

    /// <summary>envlight_frame: a frame descriptor; the pixels are borrowed for the call only.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct envlight_frame
    {
        /// <summary>sizeof(envlight_frame) as this mirror declares it; set by <see cref="Sized"/>.</summary>
        public uint struct_size;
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

        /// <summary>All zero but struct_size (ENVLIGHT_FRAME_INIT).</summary>
        public static envlight_frame Sized() { return new envlight_frame { struct_size = EnvLightAbi.SizeOf<envlight_frame>() }; }
    }

    /// <summary>envlight_result: SH arrays follow the SH contract (sh[c*9+i], radiance, Unity axes).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public unsafe struct envlight_result
    {
        /// <summary>sizeof(envlight_result) as this mirror declares it; set by <see cref="Sized"/>, never written by the library.</summary>
        public uint struct_size;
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
        /// <summary>1 when the CNN ran for this frame, 0 when the probe fused it from its pixels alone (since 1.2).</summary>
        public uint cnn_ran;

        /// <summary>All zero but struct_size (ENVLIGHT_RESULT_INIT).</summary>
        public static envlight_result Sized() { return new envlight_result { struct_size = EnvLightAbi.SizeOf<envlight_result>() }; }
    }
}
