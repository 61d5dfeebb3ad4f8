/* build_id: which sources this ssaoval was compiled from.
 *
 * ssaoval_build_id is the first 16 hex digits of a SHA-256 over every
 * source file compiled in (core/build_id.cmake), computed at build time: two
 * binaries with the same version string but another shader, estimator or
 * metric have different ids. Every output records it (ssaoval.build, a
 * sweep's plan.json and each row's provenance), and every join that must
 * not mix builds (resume, merge, one results set) compares it. */
#ifndef BUILD_ID_H
#define BUILD_ID_H

extern const char ssaoval_build_id[];

#endif
