/*
 * The FMI 2.0 C types that an importer of the dbtd FMUs needs (instance and environment
 * handles, values, status, the callback struct), declared here from the definitions of
 * the FMI 2.0 standard (fmi2TypesPlatform.h, fmi2FunctionTypes.h), which are not vendored.
 * Included by the C coupling example (examples/c/string_bitrock.c) and the
 * cross-platform driver (tests/cross/driver.c).
 */
#ifndef DBTD_FMI2_H
#define DBTD_FMI2_H

#include <stddef.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#endif
