#!/usr/bin/env python3
"""Three forms of the packing law, each fitted as the committed model is (Q of the A = 8 d,
mu = 0.5 group and the five outlet packings of validation/fields, jointly), then judged on every
point of validation/paper and the new pairs (v <= 10): n = n0 (1 - x) (the committed model),
n = n0 / (1 + x) (the area per disk linear in the inertial number), n = n0 exp(-x), with
x = beta r d / W. Also the plateau packings they predict at A = 6 and 20 d (measured 0.572 and
0.768, validation/outflow_model/fields). REPORT.md, "The packing law: chosen by a blind test".

    python3 validation/outflow_model/packing_forms.py
"""
import json, math, os, sys
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from prototype import nelder_mead
R = HERE
rows = json.load(open(f'{R}/paper/comparison.json'))['rows'] + json.load(open(f'{R}/blind_linear_packing/comparison.json'))['rows']
fields=[]
for v in ["0.3","1","2","3","6"]:
    j=json.load(open(os.path.join(HERE, "..", "fields", f"v{v}", "fields.json"))); o=j["outlets"][0]
    fields.append((o["aperture"],0.5,j["belt_velocity"],o["phi_fit"]["y0"]["value"],o["phi_fit"]["y0"]["err"]))
fit=[r for r in rows if r['aperture']==8 and r['friction']==0.5]
def pack(kind,x):
    return {'lin':1-x,'inv':1/(1+x),'exp':math.exp(-x)}[kind]
def flow(kind,a,mu,v,n0,lam,beta):
    w=a-1; u0=math.sqrt(mu*lam*w); r=min(v/u0,1); s=math.sqrt(1-r*r)
    return n0*pack(kind,beta*r/w)*w/2*(v*s+u0*math.asin(r)), u0
for kind in ['lin','inv','exp']:
    def chi2(p):
        n0,lam,beta,phi0=p
        if lam<=0 or beta<0: return 1e30
        c=sum(((flow(kind,r['aperture'],r['friction'],r['v'],n0,lam,beta)[0]-r['q'])/r['q_err'])**2 for r in fit)
        for a,mu,v,phi,e in fields:
            u0=math.sqrt(mu*lam*(a-1)); c+=((phi0*pack(kind,beta*min(v/u0,1)/(a-1))-phi)/e)**2
        return c
    x,c=nelder_mead(chi2,[1.08,1.5,1.5,0.83]); x,c=nelder_mead(chi2,x)
    n0,lam,beta,phi0=x
    errs=[];worst=(0,None);byg={}
    for r in rows:
        if r['v']>10: continue
        q=flow(kind,r['aperture'],r['friction'],r['v'],n0,lam,beta)[0]; e=abs(q/r['q']-1); errs.append(e)
        g=(r['aperture'],r['friction']); byg[g]=max(byg.get(g,0),e)
        if e>worst[0]: worst=(e,(g,r['v']))
    # predicted packings at A=6,20 plateau (fields measured 0.572, 0.768)
    p6=phi0*pack(kind,beta/5); p20=phi0*pack(kind,beta/19)
    print(kind,'n0 %.4f lam %.3f beta %.3f chi2 %.1f | worst %.3f at %s mean %.4f | phi A6 %.3f (0.572) A20 %.3f (0.768)'%(n0,lam,beta,c,worst[0],worst[1],sum(errs)/len(errs),p6,p20))
    print('   ', ' '.join('%g/%g:%.3f'%(g[0],g[1],e) for g,e in sorted(byg.items())))
