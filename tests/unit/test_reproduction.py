"""The reproduction status and the study-layout tables, from tiny hand-made CSVs."""

import math

import pandas as pd
import pytest

from fracpack import reproduction as rp
from fracpack import stages_paper, tables_paper

T1 = """id,D,protocol,bc,N,ratio,phi,alpha,alpha_err,Rq_min,Rq_max,D_f,D_f_err,rR_min,rR_max,figure
gap-1575,1.46,GAP,zero,52366,1575,0.943,1.46,0.02,15.2,85.1,1.441,0.002,0.00397,0.0366,A2
dt-292,1.5,DT,periodic,125000,292,0.955,1.52,0.02,5.79,65,1.501,0.001,0.00909,0.110,DT_CP_300
dtcp-292,1.5,DT(0.95)+CP,periodic,125000,292,0.966,1.49,0.03,5.07,30.41,1.501,0.003,0.0199,0.145,DT_CP_300
cp-292,1.5,CP,periodic,125000,292,0.953,1.31,0.01,6.74,114.65,1.419,0.002,0.0101,0.148,DT_CP_300
dt-1575-trim,1.5,DT trimmed,zero,85000,1575,0.983,1.50,0.02,6.94,99.28,1.497,0.004,0.0140,0.101,DT_CP_1500
"""
T2 = """id,D,protocol,N_thousands,ratio,one_minus_phi,S_pcov,d_over_a,Np_d_thousands,mean_rp_over_d,mean_rp_over_d_err,S_d,S_d_err,D_p,D_p_err,D_c,D_c_err,alpha,alpha_err
dt-292,1.5,DT,125,292,0.045,0.08,0.79,275,1.71,0.009,0.772,0.001,1.47,0.08,1.5,0.0003,1.52,0.02
cp-292,1.5,CP,125,292,0.047,0.083,0.85,39,3.9,0.3,0.78,0.01,,,1.32,0.03,1.31,0.01
"""
# fracpack's rows: hand-made numbers, chosen so that each verdict has a known answer
EXPONENTS = pd.DataFrame([
    # gap: alpha 1.463 +- 0.010 vs 1.46 +- 0.02 -> z = 0.13 reproduces; D_f 1.327 +- 0.007
    # vs 1.441 +- 0.002 -> z = -15.7 differs; N larger than the study's: judged
    dict(case="gap-1575", D=1.48, protocol="GAP", bc="zero", N=64374, ratio=1575,
         phi=0.9463, trials=1, alpha=1.463, alpha_err=0.010, D_f=1.327, D_f_err=0.007,
         Rq_min=15.2, Rq_max=85.1, rR_min=0.00397, rR_max=0.0366),
    # dt-292 at the study's N: alpha 1.379 +- 0.003 vs 1.52 +- 0.02 -> differs
    dict(case="dt-292", D=1.5, protocol="DT", bc="periodic", N=125000, ratio=292,
         phi=0.955, trials=20, alpha=1.379, alpha_err=0.003, D_f=1.5, D_f_err=0.002,
         Rq_min=5.79, Rq_max=65, rR_min=0.00909, rR_max=0.11),
    # the contact variant: another protocol label, never matched to the study's DT
    dict(case="dt-292-contact", D=1.5, protocol="DT, contact", bc="periodic", N=125000,
         ratio=292, phi=0.955, trials=20, alpha=1.52, alpha_err=0.003, D_f=1.5,
         D_f_err=0.002, Rq_min=5.79, Rq_max=65, rR_min=0.00909, rR_max=0.11),
    # cp-292 at N = 9980 < 125000: not run at the study's size
    dict(case="cp-292", D=1.5, protocol="CP", bc="periodic", N=9980, ratio=292, phi=0.95,
         trials=3, alpha=1.316, alpha_err=0.003, D_f=1.420, D_f_err=0.002,
         Rq_min=6.74, Rq_max=114.65, rR_min=0.0101, rR_max=0.148),
    # no dtcp row at 292 (only at 34): not run; no trimmed row at all: not run
    dict(case="dtcp-34", D=1.5, protocol="DT+CP", bc="periodic", N=2000, ratio=34,
         phi=0.934, trials=3, alpha=0.851, alpha_err=0.027, D_f=1.545, D_f_err=0.005,
         Rq_min=5, Rq_max=30, rR_min=0.1, rR_max=0.5),
])
PORES = pd.DataFrame([
    dict(case="cp-292", D=1.5, protocol="CP", bc="periodic", trials=3, N=125000, ratio=292,
         count="pixels", one_minus_phi=0.050, one_minus_phi_sem=0.001, S_pcov=0.083,
         S_pcov_sem=0.001, d_over_a=0.89, d_over_a_sem=0.01, Np_d=39500, Np_d_sem=400,
         mean_rp_over_d=3.8, mean_rp_over_d_sem=0.1, S_d=0.79, S_d_sem=0.01, D_p="no range",
         D_p_sem=None, D_c=1.563, D_c_sem=0.01, alpha=1.316, alpha_err=0.003),
    # dt-292 of fracpack is periodic; the study's Table II caption gives zero BC for DT
    dict(case="dt-292", D=1.5, protocol="DT", bc="periodic", trials=20, N=125000, ratio=292,
         count="pixels", one_minus_phi=0.045, one_minus_phi_sem=0.0, S_pcov=0.023,
         S_pcov_sem=0.001, d_over_a=0.97, d_over_a_sem=0.01, Np_d=200000, Np_d_sem=1000,
         mean_rp_over_d=1.5, mean_rp_over_d_sem=0.01, S_d=0.7, S_d_sem=0.01, D_p=1.4,
         D_p_sem=0.01, D_c=1.53, D_c_sem=0.001, alpha=1.379, alpha_err=0.003),
])


@pytest.fixture
def study(tmp_path):
    d = tmp_path / "study"
    d.mkdir()
    (d / "table1.csv").write_text(T1)
    (d / "table2.csv").write_text(T2)
    return d


def cell(status, study_id, quantity, table="I"):
    sel = status[(status.study_id == study_id) & (status.quantity == quantity)
                 & (status.table == table)]
    assert len(sel) == 1
    return sel.iloc[0]


def test_printed_error_and_protocol_key():
    assert rp.printed_error("0.955") == pytest.approx(5e-4)
    assert rp.printed_error("125") == 0.5
    assert rp.printed_error("1.5e-3") == pytest.approx(5e-5)
    assert math.isnan(rp.printed_error(""))
    assert rp.protocol_key("DT(0.95)+CP") == rp.protocol_key("DT+CP") == "DT+CP"
    assert rp.protocol_key("DT trimmed") == rp.protocol_key("DT, trimmed")
    assert rp.protocol_key("DT, contact") != rp.protocol_key("DT")
    assert rp.table2_bc("CP") == "periodic" and rp.table2_bc("DT") == "zero"


def test_verdicts_recomputed(study, tmp_path):
    exp, por = tmp_path / "exponents.csv", tmp_path / "pores.csv"
    EXPONENTS.to_csv(exp, index=False)
    PORES.to_csv(por, index=False)
    status = stages_paper.reproduction(study, exp, por, tmp_path / "out" / "reproduction")
    assert len(status) == 5 * 3 + 2 * 9
    # every verdict recomputed here from the rule, from the numbers the test wrote
    for _, r in status.iterrows():
        if r.verdict in (rp.NOT_RUN, rp.NOT_AT_SIZE, rp.NO_VALUE):
            continue
        comb = math.hypot(r.study_err, r.fracpack_err if math.isfinite(r.fracpack_err) else 0)
        assert r.combined_err == pytest.approx(comb)
        want = rp.REPRODUCES if abs(r.fracpack - r.study) <= 2 * comb else rp.DIFFERS
        assert r.verdict == want, (r.study_id, r.quantity)
    g = cell(status, "gap-1575", "alpha")
    assert g.verdict == rp.REPRODUCES and g.z == pytest.approx(0.003 / math.hypot(.02, .01))
    g = cell(status, "gap-1575", "D_f")
    assert g.verdict == rp.DIFFERS and g.z == pytest.approx(-0.114 / math.hypot(.002, .007))
    assert g.section == "4-gap"
    # phi of GAP: the study's 0.943 +- 0.0005 (its rounding), fracpack 0.9463 exact
    g = cell(status, "gap-1575", "phi")
    assert g.study_err == pytest.approx(5e-4) and g.verdict == rp.DIFFERS
    assert cell(status, "dt-292", "alpha").verdict == rp.DIFFERS
    assert cell(status, "dt-292", "alpha").case == "dt-292"      # not dt-292-contact
    assert cell(status, "dt-292", "D_f").verdict == rp.REPRODUCES     # 1.5 vs 1.501
    assert cell(status, "cp-292", "alpha").verdict == rp.NOT_AT_SIZE
    # not run: no number, in the DataFrame's written CSV and in the Markdown
    for sid in ("dtcp-292", "dt-1575-trim"):
        r = cell(status, sid, "alpha")
        assert r.verdict == rp.NOT_RUN and math.isnan(r.fracpack) and pd.isna(r.case)
    # Table II: cp-292 matched (BC periodic), its D_p has no value on either side
    assert cell(status, "cp-292", "S_pcov", "II").verdict == rp.REPRODUCES
    assert cell(status, "cp-292", "N_p(d)/1e3", "II").fracpack == pytest.approx(39.5)
    assert cell(status, "cp-292", "D_p", "II").verdict == rp.NO_VALUE
    # DT in Table II is zero BC by the study's caption: fracpack's periodic dt-292 is not it
    r = cell(status, "dt-292", "d/a", "II")
    assert r.verdict == rp.NOT_RUN and "periodic" in r.note

    written = pd.read_csv(tmp_path / "out" / "reproduction.csv")
    nr = written[written.verdict == rp.NOT_RUN]
    assert len(nr) == 3 + 3 + 9 and nr[["fracpack", "fracpack_err", "z", "fracpack_N"]].isna().all().all()
    again = written[~written.verdict.isin([rp.NOT_RUN, rp.NOT_AT_SIZE, rp.NO_VALUE])]
    want = [rp.REPRODUCES if abs(f - s) <= 2 * math.hypot(se, fe if math.isfinite(fe) else 0)
            else rp.DIFFERS
            for f, s, se, fe in zip(again.fracpack, again.study, again.study_err,
                                    again.fracpack_err)]
    assert list(again.verdict) == want
    md = (tmp_path / "out" / "reproduction.md").read_text()
    rows = [ln for ln in md.splitlines() if ln.startswith("| I | dtcp-292 | alpha")]
    assert len(rows) == 1 and "| not run | " in rows[0] and "1.49 ± 0.03" in rows[0]
    assert "[differs](../../docs/results.md#4-gap)" in md
    assert (tmp_path / "out" / "reproduction.tex").is_file()


def test_no_pores_table_every_table2_row_not_run(study, tmp_path):
    exp = tmp_path / "exponents.csv"
    EXPONENTS.to_csv(exp, index=False)
    status = stages_paper.reproduction(study, exp, None, tmp_path / "r")
    assert (status[status.table == "II"].verdict == rp.NOT_RUN).all()


def md_rows(text):
    lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines]


def test_study_layout_tables(tmp_path):
    exp, por = tmp_path / "exponents.csv", tmp_path / "pores.csv"
    EXPONENTS.to_csv(exp, index=False)
    PORES.to_csv(por, index=False)
    stages_paper.study_tables(exp, por, tmp_path / "t1", tmp_path / "t2")
    head, *body = md_rows((tmp_path / "t1.md").read_text())
    assert head == ["D", "protocol", "BC", "N", "R/a", "phi", "alpha", "Rq_min", "Rq_max",
                    "D_f", "r_min/R ×10³", "r_max/R ×10³"]
    gap = body[0]
    assert gap[:6] == ["1.48", "GAP", "zero", "64374", "1575", "0.946"]
    assert gap[6] == "1.463(10)" and gap[10] == "3.97" and gap[11] == "36.6"
    csv1 = pd.read_csv(tmp_path / "t1.csv")
    assert list(csv1.columns) == list(tables_paper.STUDY_TABLE1_CSV)
    assert csv1.rR_min_e3[0] == pytest.approx(3.97)
    head, *body = md_rows((tmp_path / "t2.md").read_text())
    assert head == ["D", "protocol", "N/1e3", "R/a", "1 - phi", "S_pcov", "d/a", "N_p(d)/1e3",
                    "<r>_p/d", "S_d", "D_p", "D_c", "alpha"]
    assert body[0][2] == "125" and body[0][7] == "39.5(4)" and body[0][10] == "no range"
    csv2 = pd.read_csv(tmp_path / "t2.csv")
    assert list(csv2.columns) == list(tables_paper.STUDY_TABLE2_CSV)
    assert csv2.Np_d_thousands[0] == pytest.approx(39.5)
    assert r"\toprule" in (tmp_path / "t2.tex").read_text()


def test_a_table_that_is_not_one_is_refused(study, tmp_path):
    from fracpack.errors import InvalidFile

    bad = tmp_path / "bad.csv"
    bad.write_text("case,D,protocol,bc,N,ratio\ngap-1575,GAP,zero,64374,1575,x\n")
    with pytest.raises(InvalidFile, match="non-number"):
        stages_paper.reproduction(study, bad, None, tmp_path / "r")
    bad.write_text("case,alpha\ndt,1.3\n")
    with pytest.raises(InvalidFile, match="no column 'protocol'"):
        stages_paper.reproduction(study, bad, None, tmp_path / "r")
    assert not (tmp_path / "r.csv").exists()


def test_the_commands(study, tmp_path):
    from fracpack.cli import main

    exp, por = tmp_path / "exponents.csv", tmp_path / "pores.csv"
    EXPONENTS.to_csv(exp, index=False)
    PORES.to_csv(por, index=False)
    assert main(["reproduction", "--study", str(study), "--exponents", str(exp), "--pores",
                 str(por), "--out", str(tmp_path / "r"), "--no-progress"]) == 0
    assert pd.read_csv(tmp_path / "r.csv").verdict.isin(rp.VERDICTS).all()
    assert main(["study-tables", "--exponents", str(exp), "--pores", str(por), "--out",
                 str(tmp_path / "t1"), "--out-pores", str(tmp_path / "t2"),
                 "--no-progress"]) == 0
    assert (tmp_path / "t2.tex").is_file()
    # a figure with none of its cases: drawn, its cases named as not run, in the caption too
    out = tmp_path / "fig.png"
    assert main(["plot-paper", "DT_CP_300", "--study", str(study), "--out", str(out),
                 "--caption", str(tmp_path / "fig.rst"), "--no-progress"]) == 0
    cap = (tmp_path / "fig.rst").read_text()
    assert out.stat().st_size > 0 and cap.count("**not run**") == 3


def test_readings_side_by_side(study, tmp_path):
    """Two runs that differ by one variant: the second's rows beside the first's, and the
    shift recomputed here from the numbers the test wrote."""
    from fracpack.cli import main

    base, other = tmp_path / "quantiles", tmp_path / "random"
    for d in (base, other):
        d.mkdir()
    EXPONENTS.to_csv(base / "exponents.csv", index=False)
    PORES.to_csv(base / "pores.csv", index=False)
    moved = EXPONENTS[EXPONENTS.case.isin(["dt-292", "cp-292"])].copy()
    moved.loc[moved.case == "dt-292", ["alpha", "alpha_err"]] = [1.50, 0.004]
    moved.to_csv(other / "exponents.csv", index=False)          # no pores table: II not run
    out = tmp_path / "out" / "readings"
    table = stages_paper.reproduction_readings(study, {"quantiles": base, "random": other}, out)
    # only the rows where the second reading ran: dt-292 and cp-292 of Table I
    assert sorted(set(table.study_id)) == ["cp-292", "dt-292"] and (table.table == "I").all()
    r = table[(table.study_id == "dt-292") & (table.quantity == "alpha")].iloc[0]
    assert r.fracpack_quantiles == 1.379 and r.fracpack_random == 1.50
    assert r["shift"] == pytest.approx(1.50 - 1.379)
    assert r.shift_err == pytest.approx(math.hypot(0.003, 0.004))
    assert r.shift_z == pytest.approx((1.50 - 1.379) / math.hypot(0.003, 0.004))
    # the random reading's verdict by the same rule: |1.50 - 1.52| <= 2 hypot(0.02, 0.004)
    assert r.verdict_random == rp.REPRODUCES and r.verdict_quantiles == rp.DIFFERS
    assert r.z_random == pytest.approx(-0.02 / math.hypot(0.02, 0.004))
    md = (tmp_path / "out" / "readings.md").read_text()
    assert "| fracpack (quantiles) |" in md and "| random - quantiles |" in md
    line = next(ln for ln in md.splitlines() if ln.startswith("| I | dt-292 | alpha"))
    assert "1.500(4)" in line and "1.379(3)" in line and "| +0.121(5), z +24.2 |" in line
    written = pd.read_csv(tmp_path / "out" / "readings.csv")
    assert len(written) == len(table) and "shift_z" in written.columns
    # bad readings: refused by the option, exit 2, nothing written
    for args in (["--reading", f"quantiles={base}"],
                 ["--reading", f"quantiles={base}", "--reading", str(other)],
                 ["--reading", f"quantiles={base}", "--reading", f"random={tmp_path / 'none'}"]):
        with pytest.raises(SystemExit) as err:
            main(["reproduction-readings", "--study", str(study), *args, "--out",
                  str(tmp_path / "bad"), "--no-progress"])
        assert err.value.code == 2
    assert not (tmp_path / "bad.csv").exists()
    with pytest.raises(ValueError, match="two readings"):
        rp.side_by_side({"quantiles": table})
