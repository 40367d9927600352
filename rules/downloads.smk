# Every download of the workflow: a rule whose output Snakemake checks against its SHA-256 (ensure), in
# {WORK}/downloads; the jobs that read a download take it as input.
import sys

localrules:
    human_wheel,  # on the submitting host, which reaches the package registry (cluster nodes may not)


rule human_wheel:
    """The anny wheel (the human: msk/human.py), fetched by pip with its registry settings and checked
    against the SHA-256 that PyPI lists for it."""
    output:
        ensure(HUMAN_WHEEL, sha256="bad70bdc2be0dfa9880d60129c3a1339678f08f493184f637dc2825c3e27b8d2"),
    params:
        requirement=f"anny=={ANNY_VERSION}",
        python=sys.executable,
    log:
        f"{LOGS}/human_wheel.log",
    conda:
        "../envs/msk.yaml"
    shell:
        "{params.python} -m pip download --no-deps --only-binary :all: --dest $(dirname {output}) "
        "{params.requirement} > {log} 2>&1"
