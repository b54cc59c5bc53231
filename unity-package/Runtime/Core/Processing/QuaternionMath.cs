// Minimal quaternion maths on plain arrays (x, y, z, w), for the UnityEngine-free layer.
// Same convention as UnityEngine.Quaternion * Vector3 and glam::Quat::mul_vec3: v' = q v q^-1.
using System;

namespace EnvLight
{
    public static class QuaternionMath
    {
        /// <summary>out = q * v (q need not be normalised; it is normalised here). out may alias v.</summary>
        public static void Rotate(float[] q, float[] v, float[] result)
        {
            double n = Math.Sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2] + (double)q[3] * q[3]);
            if (!(n > 0.0)) throw new ArgumentException("zero-length quaternion", "q");
            double x = q[0] / n, y = q[1] / n, z = q[2] / n, w = q[3] / n;
            double vx = v[0], vy = v[1], vz = v[2];
            // t = 2 * cross(q.xyz, v); v' = v + w t + cross(q.xyz, t)
            double tx = 2.0 * (y * vz - z * vy), ty = 2.0 * (z * vx - x * vz), tz = 2.0 * (x * vy - y * vx);
            result[0] = (float)(vx + w * tx + (y * tz - z * ty));
            result[1] = (float)(vy + w * ty + (z * tx - x * tz));
            result[2] = (float)(vz + w * tz + (x * ty - y * tx));
        }

        /// <summary>Hamilton product a*b (apply b first, then a).</summary>
        public static float[] Multiply(float[] a, float[] b)
        {
            return new[]
            {
                a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
                a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
                a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
                a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
            };
        }

        /// <summary>
        /// Camera-to-world rotation of an image's own axes: the camera rotation composed with the image's
        /// clockwise rotation <paramref name="clockwiseDegrees"/> (the rotation that would make the image
        /// upright, e.g. WebCamTexture.videoRotationAngle). Turning the image clockwise by a makes it
        /// upright, so the image's up axis is the camera's up turned clockwise by a as seen looking
        /// along +z, which in Unity's left-handed axes is a rotation of -a about +z.
        /// </summary>
        public static float[] ImageToWorld(float[] cameraToWorld, int clockwiseDegrees)
        {
            return Multiply(cameraToWorld, AngleAxis(-clockwiseDegrees, 0f, 0f, 1f));
        }

        /// <summary>Rotation by angleDegrees about a unit axis (same as UnityEngine.Quaternion.AngleAxis).</summary>
        public static float[] AngleAxis(float angleDegrees, float ax, float ay, float az)
        {
            double h = angleDegrees * Math.PI / 360.0, s = Math.Sin(h);
            return new[] { (float)(ax * s), (float)(ay * s), (float)(az * s), (float)Math.Cos(h) };
        }
    }
}
