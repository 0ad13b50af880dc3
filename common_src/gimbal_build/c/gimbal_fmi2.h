/*
 * The generic FMI 2.0 co-simulation layer of the native blocks
 * (gimbal_fmi2.c, docs/NATIVE.md).
 *
 * A block is its physics module (<block>_model.c: plain C, the contract
 * of docs/NATIVE.md) and an adapter that gimbal_build.native_block
 * generates from the block's Python tables: the variable table below and
 * the hooks that call the module, as the one `gf_block` of the library.
 * The layer implements every fmi2 function over them.
 */
#ifndef GIMBAL_FMI2_H
#define GIMBAL_FMI2_H

#include <stddef.h>

/* What FMI type reads and sets a variable; an Enumeration is an Integer. */
typedef enum { GF_REAL, GF_INTEGER, GF_STRING } GfType;

typedef enum { GF_PARAMETER, GF_INPUT, GF_OUTPUT } GfCausality;

/* One ScalarVariable. A parameter is the field at byte `offset` of the
   block's Params struct (double, int, or char[size] for a String); an input
   or output is element `offset` of the double arrays u and y that the hooks
   take, starting at `start`. A name of NULL marks an unused value reference.
   A String that does not fit its field is refused by fmi2SetString, unless
   `cut`: the block's check refuses every text longer than size - 2 bytes, so
   the text is kept cut to size - 1 bytes, still too long, and the check
   reports it at fmi2ExitInitializationMode in the Python block's words. */
typedef struct {
    const char *name;
    GfType type;
    GfCausality causality;
    size_t offset;
    size_t size;
    int cut;
    double start;
} GfVariable;

/* A block: its identity, its variables indexed by value reference, the
   sizes of its Params and Model structs, and its physics as hooks over
   them (docs/NATIVE.md). `step` writes the first n_eager outputs; when
   n_eager < n_outputs, `lazy` writes the others for the current state when
   they are first read after a step (the plant's cheap advance). */
typedef struct {
    const char *model_identifier;
    const char *guid;
    const GfVariable *variables;
    size_t n_variables;
    size_t n_inputs, n_outputs, n_eager;
    size_t params_size, model_size;
    void (*defaults)(void *params);
    int (*check)(const void *params, char *why, size_t size);
    void (*init)(void *model, const void *params);
    void (*observe)(void *model, double t, const double *u, double *y);
    void (*step)(void *model, double t, double h, const double *u, double *y);
    void (*lazy)(void *model, double *y);
} GfBlock;

#if defined(__GNUC__) && !defined(_WIN32)
#define GF_HIDDEN __attribute__((visibility("hidden")))
#else
#define GF_HIDDEN
#endif

/* Defined by the block's generated adapter. */
extern GF_HIDDEN const GfBlock gf_block;

#endif
