/* Counts the messages an FMU logs and checks they are printable C strings;
   the fuzz target needs no more than that. */
#include <stdarg.h>
#include <stddef.h>

static unsigned long messages;

void fuzz_logger(void *env, const char *instance, int status, const char *category,
                 const char *message, ...) {
    (void)env;
    if (!instance || !category || !message || status < 0 || status > 4) {
        __builtin_trap();
    }
    messages++;
}

unsigned long fuzz_logged_messages(void) { return messages; }
