// ARFoundationFrameSource's CPU-image path: converted straight to the estimation size, its callback
// (on whatever thread AR Foundation uses) handed to the sink on the main thread, nothing allocated.
using System;
using System.Reflection;
using System.Threading;
using EnvLight;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.XR.ARFoundation;
using UnityEngine.XR.ARSubsystems;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class ArFoundationSourceTests : StubFixture
    {
        ARCameraManager m_Camera;
        ARFoundationFrameSource m_Source;
        CapturingSink m_Sink;
        Action m_Update;

        [SetUp]
        public void ArCamera()
        {
            m_Camera = new GameObject("AR camera").AddComponent<ARCameraManager>();
            m_Camera.StubSetCpuImage(new Vector2Int(1920, 1440), new XRCameraIntrinsics(new Vector2(1500, 1500), new Vector2(960, 720), new Vector2Int(1920, 1440)));
            m_Source = new GameObject("source").AddComponent<ARFoundationFrameSource>();
            m_Source.cameraManager = m_Camera;
            m_Sink = new CapturingSink();
            // The source's Update (the Unity message) as a delegate, so a test can run it without the stand-in's reflection.
            m_Update = (Action)Delegate.CreateDelegate(typeof(Action), m_Source,
                typeof(ARFoundationFrameSource).GetMethod("Update", BindingFlags.Instance | BindingFlags.NonPublic));
        }

        Delegate Acquire()
        {
            m_Camera.StubRaiseFrame(new ARCameraFrameEventArgs { timestampNs = 1000 });
            Assert.IsTrue(m_Source.TryAcquireFrame(m_Sink));
            XRCpuImage.ConversionParams p;
            Delegate callback;
            Assert.IsTrue(m_Camera.StubPendingConversion(out p, out callback));
            return callback;
        }

        [Test]
        public void TheCpuImageIsConvertedStraightToTheEstimationSize()
        {
            // 1920x1440 RGBA is 11 MB; the manager estimates at 256 on the long side.
            Acquire();
            XRCpuImage.ConversionParams p;
            Delegate cb;
            m_Camera.StubPendingConversion(out p, out cb);
            Assert.AreEqual(new Vector2Int(256, 192), p.outputDimensions, "XRCpuImage downsamples while converting (aspect kept)");
            Assert.AreEqual(TextureFormat.RGBA32, p.outputFormat);
            Assert.AreEqual(new RectInt(0, 0, 1920, 1440), p.inputRect, "the whole image");
            m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 90);
            m_Update();
            Assert.AreEqual(1, m_Sink.Pixels);
            Assert.AreEqual(256, m_Sink.LastWidth); Assert.AreEqual(192, m_Sink.LastHeight);
            Assert.AreEqual(90, m_Sink.LastFirstByte);
            m_Sink.MaxSide = 128;
            Acquire();
            m_Camera.StubPendingConversion(out p, out cb);
            Assert.AreEqual(new Vector2Int(128, 96), p.outputDimensions, "follows the sink's size");
        }

        [Test]
        public void AConversionCompletedOnAnotherThreadReachesTheSinkOnTheMainThread()
        {
            int main = Thread.CurrentThread.ManagedThreadId;
            Acquire();
            int callbackThread = 0;
            var t = new Thread(() => { callbackThread = Thread.CurrentThread.ManagedThreadId; m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 77); });
            t.Start(); t.Join();
            Assert.AreNotEqual(main, callbackThread);
            Assert.AreEqual(0, m_Sink.Pixels, "nothing reaches the sink from the callback's thread");
            Assert.IsFalse(m_Source.TryAcquireFrame(m_Sink), "one conversion at a time");
            StubControl.Step();                                   // the source's Update
            Assert.AreEqual(1, m_Sink.Pixels);
            Assert.AreEqual(main, m_Sink.LastThread, "delivered on the main thread");
            Assert.AreEqual(77, m_Sink.LastFirstByte, "the bytes copied while the callback's array was valid");
            Assert.IsTrue(m_Sink.LastInfo.intrinsics.HasValue);
        }

        [Test]
        public void AFailedConversionIsReportedAndTheNextFrameConverts()
        {
            Acquire();
            m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Failed, 0);
            m_Update();
            Assert.AreEqual(1, m_Sink.Fails);
            StringAssert.Contains("Failed", m_Sink.LastFailure);
            Acquire();
            m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 5);
            m_Update();
            Assert.AreEqual(1, m_Sink.Pixels);
        }

        [Test]
        public void AConversionThatOutlivesItsSourceIsDroppedNotDelivered()
        {
            Acquire();
            m_Source.enabled = false;
            Assert.AreEqual(1, m_Sink.Fails, "the started acquisition is ended");
            m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 9);
            m_Source.enabled = true;
            m_Update();
            Assert.AreEqual(0, m_Sink.Pixels, "the stale image is not handed over");
            Acquire();
            m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 10);
            m_Update();
            Assert.AreEqual(1, m_Sink.Pixels);
            Assert.AreEqual(10, m_Sink.LastFirstByte);
        }

        [Test]
        public void EveryFrameUsesTheSameCallbackAndAllocatesNothing()
        {
            // The finding: a closure and a delegate per frame. The callback must be one delegate bound to the source,
            // and a frame's main-thread work (frameReceived, acquire, hand-over) must allocate nothing. The conversion
            // completes on its own thread, as on a device; its allocations are not the source's.
            var callbacks = new Delegate[3];
            for (int i = 0; i < 3; i++) { callbacks[i] = Acquire(); m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 1); m_Update(); }
            Assert.AreSame(callbacks[0], callbacks[1]);
            Assert.AreSame(callbacks[1], callbacks[2]);
            Assert.AreSame(m_Source, callbacks[0].Target, "a method of the source, not a closure");

            var go = new AutoResetEvent(false); var done = new AutoResetEvent(false);
            bool stop = false;
            var completer = new Thread(() => { while (true) { go.WaitOne(); if (stop) return; m_Camera.StubCompleteConversion(XRCpuImage.AsyncConversionStatus.Ready, 3); done.Set(); } });
            completer.Start();
            try
            {
                var args = new ARCameraFrameEventArgs { timestampNs = 5 };
                XRCpuImage.ConversionParams p; Delegate cb;
                for (int warm = 0; warm < 3; warm++) { m_Camera.StubRaiseFrame(args); m_Source.TryAcquireFrame(m_Sink); go.Set(); done.WaitOne(); m_Update(); }
                int before = m_Sink.Pixels;
                long bytes = GC.GetAllocatedBytesForCurrentThread();
                for (int i = 0; i < 50; i++)
                {
                    m_Camera.StubRaiseFrame(args);
                    m_Source.TryAcquireFrame(m_Sink);
                    go.Set(); done.WaitOne();
                    m_Update();
                }
                long allocated = GC.GetAllocatedBytesForCurrentThread() - bytes;
                Assert.AreEqual(before + 50, m_Sink.Pixels, "50 frames went through");
                Assert.IsFalse(m_Camera.StubPendingConversion(out p, out cb));
                Assert.AreEqual(0, allocated, "managed bytes for 50 frames on the main thread");
            }
            finally { stop = true; go.Set(); completer.Join(); }
        }
    }
}
