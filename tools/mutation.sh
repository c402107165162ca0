#!/usr/bin/env bash
# Mutation testing of the soundness-critical code with mutmut 3 (not in the default test run).
#
#   tools/mutation.sh            # the LMI soundness-deciding functions (about 40 min on 1 core)
#   tools/mutation.sh analyses   # the decisive functions of lmi, valueset, kharitonov, polytopic
#   tools/mutation.sh all        # every function of the configured files ([tool.mutmut])
#   tools/mutation.sh 'robustyaw.analyses.balls.*'   # any mutmut name patterns
#
# Configuration (files, test subset) is [tool.mutmut] in pyproject.toml; mutants and
# results live in mutants/ (git-ignored). Afterwards: `python -m mutmut results` lists
# survivors, `python -m mutmut show NAME` shows one. docs/mutation.md records the last
# score and justifies every surviving mutant.
set -euo pipefail
cd "$(dirname "$0")/.."

C='robustyaw.analyses.certificate'
V='robustyaw.analyses.verification'
SOUNDNESS=(
    "$C.xǁSolverStatusǁfrom_cvxpy*"
    "$C.xǁLyapunovCertificateǁ__post_init__*"
    "$C.xǁLyapunovCertificateǁverify*"
    "$C.xǁLyapunovCertificateǁcertified*"
    "$C.x__ro*"
    "robustyaw.analyses.lmi_checks.*"
    "robustyaw.analyses.balls.*"
    "$V.xǁCheckǁ*"
    "$V.xǁVerificationReportǁ__post_init__*"
    "$V.xǁVerificationReportǁfrom_checks*"
    "$V.xǁVerificationReportǁfailure*"
    "$V.xǁVerificationReportǁcombine*"
    "$V.xǁVerificationReportǁ__bool__*"
    "$V.x_partition_check*"
)
A='robustyaw.analyses'
ANALYSES=(
    "$A.lmi.x__solve*" "$A.lmi.x__check_common*" "$A.lmi.x__value*"
    "$A.valueset.x_frequency_cutoff*" "$A.valueset.x__part_bound*"
    "$A.valueset.x__derivative_bounds*" "$A.valueset.x__interval_margins*"
    "$A.valueset.x_zero_exclusion_test*" "$A.valueset.x__vertices*" "$A.valueset.x__jw_powers*"
    "$A.kharitonov.x_kharitonov_polynomials*" "$A.kharitonov.x_kharitonov*"
    "$A.kharitonov.x__abscissa*"
    "$A.polytopic.x_segment_crossings*" "$A.polytopic.x_vertex_lemma_applies*"
    "$A.polytopic.x__degree_invariant*" "$A.polytopic.x_vertex_test*"
    "$A.polytopic.x_edge_test*" "$A.polytopic.x_hurwitz_matrix*"
)
if [[ $# -eq 0 ]]; then
    set -- "${SOUNDNESS[@]}"
elif [[ $1 == analyses ]]; then
    set -- "${ANALYSES[@]}"
elif [[ $1 == all ]]; then
    shift
fi
nice python -m mutmut run --max-children "${MUTMUT_CHILDREN:-1}" "$@"
python -m mutmut results
