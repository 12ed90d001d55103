/* Checks shared by the C test rigs: each failed check prints where and why, then exits 1. */
#ifndef DBTD_TEST_CHECK_H
#define DBTD_TEST_CHECK_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dbtd.h"

#define TEST_PI 3.14159265358979323846

static unsigned long checks_passed = 0;

#define CHECK(cond)                                                                    \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);   \
            exit(1);                                                                   \
        }                                                                              \
        checks_passed++;                                                               \
    } while (0)

/* The call returns `expected`; any other status fails with the library's message. */
#define CHECK_STATUS(call, expected)                                                   \
    do {                                                                               \
        dbtd_status got_ = (call);                                                     \
        if (got_ != (expected)) {                                                      \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s; message: %s\n",       \
                    __FILE__, __LINE__, #call, dbtd_status_name((int32_t)got_),        \
                    dbtd_status_name((int32_t)(expected)), dbtd_last_error_message()); \
            exit(1);                                                                   \
        }                                                                              \
        checks_passed++;                                                               \
    } while (0)

#define CHECK_OK(call) CHECK_STATUS(call, DBTD_STATUS_OK)

/* The call fails with `expected`, and the thread's message is not empty and contains
 * `needle`. */
#define CHECK_ERROR(call, expected, needle)                                            \
    do {                                                                               \
        CHECK_STATUS(call, expected);                                                  \
        const char *msg_ = dbtd_last_error_message();                                  \
        if (msg_ == NULL || msg_[0] == '\0' || strstr(msg_, (needle)) == NULL) {       \
            fprintf(stderr, "%s:%d: message of %s lacks \"%s\": \"%s\"\n", __FILE__,   \
                    __LINE__, #call, (needle), msg_ ? msg_ : "(null)");                \
            exit(1);                                                                   \
        }                                                                              \
    } while (0)

#endif
