/* The fmi2CallbackLogger of the fuzz harness: formats the message the way an importer does
 * (vsnprintf of the FMU's format and arguments) and hands the result to the Rust side, which
 * checks it. A format that does not match its arguments would show up under ASan here. */
#include <stdarg.h>
#include <stdio.h>

void fuzz_log_sink(void *env, const char *instance_name, unsigned int status,
                   const char *category, const char *message);

void fuzz_logger(void *env, const char *instance_name, unsigned int status,
                 const char *category, const char *message, ...) {
    char buf[8192];
    if (message == NULL) {
        fuzz_log_sink(env, instance_name, status, category, NULL);
        return;
    }
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    fuzz_log_sink(env, instance_name, status, category, buf);
}
