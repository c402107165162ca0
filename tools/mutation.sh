#!/usr/bin/env bash
# Mutation testing of the soundness-critical code with mutmut 3 (not in the default test run).
#
#   tools/mutation.sh            # the soundness-deciding functions (about 15-20 min on 1 core)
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
if [[ $# -eq 0 ]]; then
    set -- "${SOUNDNESS[@]}"
elif [[ $1 == all ]]; then
    shift
fi
nice python -m mutmut run --max-children "${MUTMUT_CHILDREN:-1}" "$@"
python -m mutmut results
