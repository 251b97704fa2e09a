#!/bin/sh
# Re-runs every measurement of SPEC.md (about 10 s in total on one core) and prints the table.
set -e
cd "$(dirname "$0")"
L="nice liggghts -log none"
$L -in in.pulloff_sjkr > out.pulloff_a
$L -in in.pulloff_sjkr -var coh sjkr2 -var ced 1.432e8 -var tag a2 > out.pulloff_a2
$L -in in.pull_damping -var e 0.5 -var coh off -var tag ndamp -var nrun 15000 > out.pull_ndamp
$L -in in.slide_history -var coh off > out.slide_b
$L -in in.slide_history -var coh sjkr -var tag b_coh > out.slide_b_coh
$L -in in.slide_history -var coh sjkr -var extra "tangential_reduce on" -var tag b_cohred > out.slide_b_cohred
for m in hertz thornton_ning; do $L -in in.slide_damping -var nmodel $m -var e 0.5 -var mu 10 -var nfwd 20000 -var nback 1 -var tag damp_$m > out.damp_$m; done
$L -in in.roll_epsd2 > out.roll_c
$L -in in.roll_epsd2 -var ax 1 -var az 0 -var tag c_tors -var nfwd 20000 -var nback 1000 > out.roll_c_tors
$L -in in.roll_epsd2 -var ax 1 -var az 0 -var extra "torsionTorque on" -var tag c_torson -var nfwd 20000 -var nback 1000 > out.roll_c_torson
$L -in in.roll_epsd2 -var rmodel cdt -var tag c_cdt -var nfwd 20000 -var nback 20000 > out.roll_c_cdt
$L -in in.roll_epsd2 -var ax 0.6 -var az 0.8 -var rmodel cdt -var tag c_cdt_tilt -var nfwd 5000 -var nback 5000 > out.roll_c_cdt_tilt
for rm in cdt epsd2; do $L -in in.roll_tn_$rm -var nfwd 20000 -var nback 1 -var tag tn_$rm > out.roll_tn_$rm; done
for c in 1.0 1.01; do $L -in in.reset_history -var cdf $c -var tag d$c > out.reset_d$c; $L -in in.reset_tn -var cdf $c -var tag tn$c > out.reset_tn$c; done
python3 analyze_a.py 2.864e8 pulloff_a.dat sjkr
python3 replica_b.py
python3 replica_b.py file=slide_b_coh.dat ced=2.864e8
python3 replica_b.py file=slide_b_cohred.dat ced=2.864e8 tred=on
python3 replica_c.py
python3 table.py
