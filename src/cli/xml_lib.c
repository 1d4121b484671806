/* xml_lib.c - see xml_lib.h. */
#include "cli/xml_lib.h"

#include <dlfcn.h>
#include <errno.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#define LIBXML2 "libxml2.so.2"

/* A symbol into a function pointer: POSIX makes dlsym's object pointer one (memcpy: no cast
 * between object and function pointers, which ISO C leaves undefined). */
static bool bind(void *lib, const char *name, void *fn, size_t size)
{
    void *sym = dlsym(lib, name);
    if (sym == NULL || size != sizeof sym) {
        return false;
    }
    memcpy(fn, &sym, size);
    return true;
}

#define BIND(field, name) bind(lib, name, &api.field, sizeof api.field)

int xl_load(const xl_api **api_out, char *msg, size_t len)
{
    static xl_api api;
    static bool loaded;
    if (loaded) {
        *api_out = &api;
        return 0;
    }
    void *lib = dlopen(LIBXML2, RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        snprintf(msg, len, "cannot load %s (Debian package libxml2): %s", LIBXML2, dlerror());
        return -ENOENT;
    }
    xmlFreeFunc *free_var = NULL; /* xmlFree is a variable of libxml2's (globals.h) */
    const bool ok = BIND(ReadFile, "xmlReadFile") && BIND(GetLastError, "xmlGetLastError") &&
        BIND(DocGetRootElement, "xmlDocGetRootElement") && BIND(StrEqual, "xmlStrEqual") &&
        BIND(FreeDoc, "xmlFreeDoc") && BIND(GetProp, "xmlGetProp") && BIND(GetLineNo, "xmlGetLineNo") &&
        BIND(AddChild, "xmlAddChild") && BIND(DocCopyNode, "xmlDocCopyNode") && BIND(SetProp, "xmlSetProp") &&
        BIND(DocDumpFormatMemoryEnc, "xmlDocDumpFormatMemoryEnc") && BIND(NewDoc, "xmlNewDoc") &&
        BIND(NewNode, "xmlNewNode") && BIND(DocSetRootElement, "xmlDocSetRootElement") &&
        (free_var = dlsym(lib, "xmlFree")) != NULL;
    if (!ok) {
        snprintf(msg, len, "%s: a function drillhil needs is missing: %s", LIBXML2, dlerror());
        dlclose(lib);
        return -ENOSYS;
    }
    api.Free = *free_var;
    loaded = true; /* the library stays loaded: the strings it returned are freed through it */
    *api_out = &api;
    return 0;
}
