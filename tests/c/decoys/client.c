/*
 * The host of tests/c/decoys/run.sh: creates a CNN estimator (no fallback) from the fixture model
 * and prints the status name. Usage: client SEARCH_SYSTEM MODEL [RUNTIME_PATH]
 */
#include <stdio.h>
#include <stdlib.h>

#include "envlight.h"

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s SEARCH_SYSTEM MODEL [RUNTIME_PATH]\n", argv[0]);
        return 2;
    }
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_config_default(&c);
    c.method = ENVLIGHT_METHOD_CNN;
    c.fallback_to_classical = 0;
    c.runtime_search_system = (uint32_t)atoi(argv[1]);
    c.model_path = argv[2];
    c.runtime_path = argc > 3 ? argv[3] : NULL;
    envlight_estimator *e = NULL;
    int32_t st = envlight_estimator_new(&c, &e);
    printf("%s\n", envlight_status_name(st));
    if (st < 0) fprintf(stderr, "last error: %s\n", envlight_last_error_message());
    envlight_estimator_free(e);
    return 0;
}
