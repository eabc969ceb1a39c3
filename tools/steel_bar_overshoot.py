#!/usr/bin/env python3
"""Overshoot of the shipped steel -> aluminium bar (host/cases/two_material_bar.toml) at seven Courant
numbers (of aluminium), in % of the incident stress: beyond the incident plateau and over the
plateau after the reflection in the steel, beyond the transmitted plateau and above 0 in the
aluminium. Usage (from the repository root): tools/steel_bar_overshoot.py LIMITER"""
import csv, subprocess, sys
lim=sys.argv[1]
Z1=7850*(200e9/7850)**0.5; Z2=2700*(70e9/2700)**0.5
inc=-Z1*1.0; tr=2*Z2/(Z1+Z2)*inc
for C in [0.15,0.3,0.5,0.7,0.9,0.99,1.0]:
    out="/tmp/exp/steel_%s_%g"%(lim,C); subprocess.run(["rm","-rf",out])
    dt=C*2.5e-3/(70e9/2700)**0.5
    r=subprocess.run(["target/release/tsph","run","host/cases/two_material_bar.toml","--out",out,"--set","scheme.limiter="+lim,"--set","time.dt=%r"%dt],capture_output=True,text=True)
    if r.returncode: print(r.stderr); continue
    rd=csv.reader(open(out+"/history.csv")); n=next(rd); rows=[[float(x) for x in r] for r in rd]
    t,s,a=n.index("t"),n.index("sigma_steel"),n.index("sigma_aluminium")
    # steel: below the incident plateau at any time; above the final plateau after 160 us
    o1=max(0,inc-min(r[s] for r in rows))/abs(inc)
    o2=max(0,max(r[s] for r in rows if r[t]>1.6e-4)-tr)/abs(inc)
    o3=max(0,tr-min(r[a] for r in rows))/abs(inc); o4=max(0,max(r[a] for r in rows))/abs(inc)
    print(lim,"steel bar C %g: overshoot beyond the incident plateau %.2g %%, over the reflected plateau %.2g %%, aluminium %.2g / %.2g %% of the incident stress"%(C,100*o1,100*o2,100*o3,100*o4))
