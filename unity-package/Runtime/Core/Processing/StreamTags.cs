// Stream tags of the estimation worker (FrameJob.Tag): 0 is the global estimate, every probe target
// gets its own. Pure C# so the rule is tested under mono.
using System.Threading;

namespace EnvLight
{
    public static class StreamTags
    {
        /// <summary>The tag of the global (full-frame) estimate.</summary>
        public const int Global = 0;

        static int s_Last;

        /// <summary>A tag no earlier call returned (positive; after 2^31 - 1 tags it starts again at 1). Thread-safe.</summary>
        public static int Next()
        {
            while (true)
            {
                int last = Volatile.Read(ref s_Last);
                int next = last == int.MaxValue ? 1 : last + 1;
                if (Interlocked.CompareExchange(ref s_Last, next, last) == last) return next;
            }
        }
    }
}
