/*
 * xml_lib.h - libxml2, loaded when it is needed (prefix xl_): `drillhil test --merge` is the only
 * command that reads XML, and libxml2 brings ICU's 31 MB data library with it. Linked into every
 * drillhil, both were mapped by every command and `drillhil run --rt`'s mlockall locked them into
 * memory (rss 44.8 MB instead of 5.3 MB, and tens of seconds before the first period under strace).
 * The calls are libxml2's own, with the types of its headers; only the binding is late.
 *
 *     const xl_api *x;  if (xl_load(&x, msg, len) < 0) ...;   x->ReadFile(path, NULL, 0) ...
 *
 * Errors: xl_load -ENOENT (libxml2.so.2 not found: the message names the Debian package),
 * -ENOSYS (a symbol missing: not the libxml2 the headers describe), with msg.
 */
#ifndef DRILLHIL_CLI_XML_LIB_H
#define DRILLHIL_CLI_XML_LIB_H

#include <stddef.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

/* The functions drillhil calls, each of its libxml2 declaration's type (__typeof__ does not
 * evaluate, so the names need no link). */
typedef struct {
    __typeof__(&xmlReadFile) ReadFile;
    __typeof__(&xmlGetLastError) GetLastError;
    __typeof__(&xmlDocGetRootElement) DocGetRootElement;
    __typeof__(&xmlStrEqual) StrEqual;
    __typeof__(&xmlFreeDoc) FreeDoc;
    __typeof__(&xmlGetProp) GetProp;
    __typeof__(&xmlGetLineNo) GetLineNo;
    __typeof__(&xmlAddChild) AddChild;
    __typeof__(&xmlDocCopyNode) DocCopyNode;
    __typeof__(&xmlSetProp) SetProp;
    __typeof__(&xmlDocDumpFormatMemoryEnc) DocDumpFormatMemoryEnc;
    __typeof__(&xmlNewDoc) NewDoc;
    __typeof__(&xmlNewNode) NewNode;
    __typeof__(&xmlDocSetRootElement) DocSetRootElement;
    xmlFreeFunc Free; /* xmlFree: what frees the strings libxml2 returns */
} xl_api;

/** Loads libxml2 once (later calls return the same table) into *api_out. 0 or negative (above). */
int xl_load(const xl_api **api_out, char *msg, size_t len);

#endif
