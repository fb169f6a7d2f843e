/*
 * The callbacks an FMI 2.0 importer hands to fmi2Instantiate that Rust cannot
 * write: fmi2CallbackLogger is variadic. The logger formats the FMU's
 * printf-style message and passes the text to the sink whose pointer is the
 * first member of the componentEnvironment (harness/src/fmu/ffi.rs,
 * `Environment`), so no symbol has to be resolved across the two languages.
 */
/* MinGW's C library formats as C99 prescribes only when asked (msvcrt's
 * vsnprintf reports truncation as -1 and lacks %zu, %lld, %Lf, ...). */
#if defined(__MINGW32__)
#define __USE_MINGW_ANSI_STDIO 1
#endif
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

/* Receives one message: `formatted` is 0 when `text` is the unformatted
 * message because formatting failed (then `text` may be NULL). */
typedef void (*harness_log_sink)(void *environment, const char *instance_name, int status,
                                 const char *category, const char *text, size_t length,
                                 int formatted);

/* The head of the Rust `Environment` (#[repr(C)], sink first). */
struct harness_environment {
    harness_log_sink sink;
};

/* Messages up to this length are formatted without an allocation. */
#define HARNESS_STACK_MESSAGE 512

void harness_fmi2_logger(void *environment, const char *instance_name, int status,
                         const char *category, const char *message, ...)
{
    struct harness_environment *env = environment;
    if (env == NULL || env->sink == NULL) {
        /* The FMU did not hand back the environment it was given. */
        fprintf(stderr, "[fmu] instance '%s' (no componentEnvironment) status %d [%s]: %s\n",
                instance_name ? instance_name : "?", status, category ? category : "",
                message ? message : "");
        return;
    }
    if (message == NULL) {
        env->sink(environment, instance_name, status, category, NULL, 0, 0);
        return;
    }

    va_list args;
    va_list measure;
    va_start(args, message);
    va_copy(measure, args);
    /* First measure, then format: messages of any length come through whole. */
    int needed = vsnprintf(NULL, 0, message, measure);
    va_end(measure);

    char stack[HARNESS_STACK_MESSAGE];
    char *text = NULL;
    if (needed >= 0) {
        size_t size = (size_t)needed + 1;
        text = size <= sizeof stack ? stack : malloc(size);
        if (text != NULL && vsnprintf(text, size, message, args) != needed) {
            if (text != stack)
                free(text);
            text = NULL;
        }
    }
    va_end(args);

    if (text == NULL) {
        /* An invalid format or no memory: the raw message loses nothing. */
        env->sink(environment, instance_name, status, category, message, 0, 0);
        return;
    }
    env->sink(environment, instance_name, status, category, text, (size_t)needed, 1);
    if (text != stack)
        free(text);
}

/* fmi2CallbackAllocateMemory: the standard asks for calloc semantics. */
void *harness_fmi2_allocate(size_t count, size_t size)
{
    return calloc(count, size);
}

void harness_fmi2_free(void *object)
{
    free(object);
}
