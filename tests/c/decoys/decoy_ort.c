/*
 * A fake ONNX Runtime for tests/c/decoys/run.sh. Whatever loads it runs its constructor, which
 * appends DECOY_TAG (the place it was planted) to the file named by ENVLIGHT_DECOY_MARKER; its
 * OrtGetApiBase returns NULL, so a library that checks what it loaded calls it incompatible.
 */
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef DECOY_TAG
#define DECOY_TAG "unknown"
#endif

__attribute__((constructor)) static void planted(void) {
    const char *marker = getenv("ENVLIGHT_DECOY_MARKER");
    if (!marker) return;
    int fd = open(marker, O_WRONLY | O_CREAT | O_APPEND, 0600);
    if (fd < 0) return;
    const char line[] = DECOY_TAG "\n";
    ssize_t n = write(fd, line, sizeof line - 1);
    (void)n;
    close(fd);
}

const void *OrtGetApiBase(void) { return NULL; }
