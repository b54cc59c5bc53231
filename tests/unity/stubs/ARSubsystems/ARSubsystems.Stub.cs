// STAND-IN for AR Foundation 5.x/6.x's Unity.XR.ARSubsystems assembly (see ../README.md and
// ../CHECKED.md): XRCpuImage and XRCameraIntrinsics as AR Foundation declares them. An XRCpuImage
// comes from the stand-in ARCameraManager (StubSetCpuImage); ConvertAsync keeps its request there
// until a test completes it (ARCameraManager.StubCompleteConversion), on the thread the test picks:
// AR Foundation documents no thread for the callback. Its NativeArray is valid only during the
// call, as AR Foundation's is (the stand-in disposes it after the callback returns).
#pragma warning disable 67, 649, 169
using System;
using System.Runtime.CompilerServices;
using Unity.Collections;
using UnityEngine;

[assembly: InternalsVisibleTo("Unity.XR.ARFoundation")]

namespace UnityEngine.XR.ARSubsystems
{
    public struct XRCameraIntrinsics : IEquatable<XRCameraIntrinsics>
    {
        Vector2 m_FocalLength, m_PrincipalPoint;
        Vector2Int m_Resolution;
        public XRCameraIntrinsics(Vector2 focalLength, Vector2 principalPoint, Vector2Int resolution)
        {
            m_FocalLength = focalLength; m_PrincipalPoint = principalPoint; m_Resolution = resolution;
        }
        public Vector2 focalLength { get { return m_FocalLength; } }
        /// <summary>From the top-left of the image, in pixels.</summary>
        public Vector2 principalPoint { get { return m_PrincipalPoint; } }
        public Vector2Int resolution { get { return m_Resolution; } }
        public bool Equals(XRCameraIntrinsics other) { return m_Resolution == other.m_Resolution; }
    }

    /// <summary>What the stand-in ARCameraManager does with a conversion request (not AR Foundation API).</summary>
    internal interface IStubCpuImageApi
    {
        void ConvertAsync(XRCpuImage.ConversionParams conversionParams, Action<XRCpuImage.AsyncConversionStatus, XRCpuImage.ConversionParams, NativeArray<byte>> onComplete);
        void DisposeImage();
    }

    public struct XRCpuImage : IDisposable, IEquatable<XRCpuImage>
    {
        [Flags] public enum Transformation { None = 0, MirrorX = 1 << 0, MirrorY = 1 << 1 }
        public enum AsyncConversionStatus { Disposed, Pending, Processing, Ready, Failed }

        public struct ConversionParams : IEquatable<ConversionParams>
        {
            RectInt m_InputRect;
            Vector2Int m_OutputDimensions;
            TextureFormat m_Format;
            Transformation m_Transformation;

            public ConversionParams(XRCpuImage image, TextureFormat format, Transformation transformation = Transformation.None)
            {
                m_InputRect = new RectInt(0, 0, image.width, image.height);
                m_OutputDimensions = new Vector2Int(image.width, image.height);
                m_Format = format;
                m_Transformation = transformation;
            }
            public RectInt inputRect { get { return m_InputRect; } set { m_InputRect = value; } }
            public Vector2Int outputDimensions { get { return m_OutputDimensions; } set { m_OutputDimensions = value; } }
            public TextureFormat outputFormat { get { return m_Format; } set { m_Format = value; } }
            public Transformation transformation { get { return m_Transformation; } set { m_Transformation = value; } }
            public bool Equals(ConversionParams other)
            {
                return m_InputRect.Equals(other.m_InputRect) && m_OutputDimensions == other.m_OutputDimensions && m_Format == other.m_Format && m_Transformation == other.m_Transformation;
            }
        }

        IStubCpuImageApi m_Api;
        Vector2Int m_Dimensions;

        internal XRCpuImage(IStubCpuImageApi api, Vector2Int dimensions) { m_Api = api; m_Dimensions = dimensions; }

        public Vector2Int dimensions { get { return m_Dimensions; } }
        public int width { get { return m_Dimensions.x; } }
        public int height { get { return m_Dimensions.y; } }
        public bool valid { get { return m_Api != null; } }

        /// <summary>As AR Foundation validates: output dimensions at most the input rect's, which lies in the image.</summary>
        public void ConvertAsync(ConversionParams conversionParams, Action<AsyncConversionStatus, ConversionParams, NativeArray<byte>> onComplete)
        {
            if (!valid) throw new InvalidOperationException("XRCpuImage is not valid.");
            var r = conversionParams.inputRect;
            if (r.x + r.width > width || r.y + r.height > height) throw new ArgumentOutOfRangeException("conversionParams", "Input rect must be completely within the original image.");
            if (conversionParams.outputDimensions.x > r.width || conversionParams.outputDimensions.y > r.height)
                throw new ArgumentOutOfRangeException("Output dimensions must be less than or equal to the inputRect's dimensions");
            m_Api.ConvertAsync(conversionParams, onComplete);
        }

        public void Dispose()
        {
            if (m_Api == null) return;
            m_Api.DisposeImage();
            m_Api = null;
        }

        public bool Equals(XRCpuImage other) { return m_Dimensions == other.m_Dimensions && ReferenceEquals(m_Api, other.m_Api); }
    }
}
