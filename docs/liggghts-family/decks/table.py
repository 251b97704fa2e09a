# numbers for the SPEC.md table (reads the .dat files written by the decks)
import math
E,nu,r=54e9,0.17,0.6e-6
Es=E/(2*(1-nu**2)); G=E/(2*(1+nu)); Gs=1/(2*(2-nu)/G); R=r/2
def rows(f): return [list(map(float,l.split())) for l in open(f) if l[0]!='#']
def rd(a,b): return abs(a-b)/abs(b)
out=[]
# (a)
for f,k,model in (('pulloff_a.dat',2.864e8,'sjkr'),('pulloff_a2.dat',1.432e8,'sjkr2')):
    rr=rows(f)
    def F(d):
        if d<=0: return 0.0
        dist=2*r-d
        A=(-math.pi/4*((dist-2*r)*dist*dist*(dist+2*r))/dist**2) if model=="sjkr" else 4*math.pi*R*d
        return 4/3*Es*math.sqrt(R)*d**1.5-k*A
    mrow=min(rr,key=lambda x:x[2]); p=F(mrow[1])
    out.append(('(a) %s k=%.4g Pa: max tension at sampled delta=%.4e m'%(model,k,mrow[1]),-p,-mrow[2]))
    pm=max(abs(x[2]-F(x[1]))/abs(F(x[1])) for x in rr if x[1]>0)
    out.append(('(a) %s: worst point of F(delta), %d points (rel diff column)'%(model,len(rr)),float('nan'),pm))
    out.append(('(a) %s: force at delta<0 (%d points), N'%(model,sum(1 for x in rr if x[1]<0)),0.0,max(abs(x[2]) for x in rr if x[1]<0)))
# (b)
for f,lab,cap in (('slide_b.dat','no cohesion','hertz'),('slide_b_coh.dat','sjkr, tangential_reduce off','hertz'),('slide_b_cohred.dat','sjkr, tangential_reduce on','net')):
    rr=rows(f); k=2.864e8 if 'sjkr' in lab else 0
    def parts(x):
        dx,dy,fx,fy=x[1],x[2],x[3],x[4]; d=math.hypot(dx,dy); en=(dx/d,dy/d); t=(-en[1],en[0])
        delta=2*r-d; Fh=4/3*Es*math.sqrt(R)*delta**1.5; A=math.pi*(r*r-d*d/4)
        return fx*t[0]+fy*t[1], -(fx*en[0]+fy*en[1]), delta, Fh, Fh-(k*A)
    x=[y for y in rr if int(y[0])==20000][0]; ft,fn,delta,Fh,Fnet=parts(x)
    kt=8*Gs*math.sqrt(R*delta)
    if lab=='no cohesion': out.append(('(b) %s: F_t at step 20000 (xi = 20000 v dt = 2e-10 m) vs k_t xi'%lab, kt*2e-10, abs(ft)))
    x=[y for y in rr if int(y[0])==60000][0]; ft,fn,delta,Fh,Fnet=parts(x)
    c=0.5*abs(Fh if cap=='hertz' else Fnet)
    out.append(('(b) %s: |F_t| on the cap (step 60000) vs mu|F_n,%s|'%(lab,cap),c,abs(ft)))
    x=[y for y in rr if int(y[0])==140000][0]; ft,fn,delta,Fh,Fnet=parts(x)
    c=0.5*abs(Fh if cap=='hertz' else Fnet)
    out.append(('(b) %s: |F_t| on the cap after reversal (step 140000)'%lab,c,abs(ft)))
    if lab=='no cohesion':
        # reversal: from the cap, F_t drops by k_t v dt per step: step 80000 = 20000 steps after reversal
        x0=[y for y in rr if int(y[0])==60000][0]; x1=[y for y in rr if int(y[0])==80000][0]
        ft0=parts(x0)[0]; ft1=parts(x1)[0]
        out.append(('(b) unloading from the cap: F_t(60000)-F_t(80000) vs k_t*20000 v dt',kt*2e-10,abs(ft0-ft1)))
# (c)
d0=1e-9; sq=math.sqrt(R*d0); kt=8*Gs*sq; kn=4/3*Es*sq; Fn=kn*d0; kr=kt*R*R; w=1e4; dt=1e-12
rr=rows('roll_c.dat'); g=lambda s:[y for y in rr if int(y[0])==s][-1]
out.append(('(c) epsd2: M at step 10000 vs k_t R^2 (w dt n)',kr*w*dt*10000,g(10000)[4]))
out.append(('(c) epsd2: M on the cap (step 50000) vs mu_r|F_n|R',0.1*Fn*R,g(50000)[4]))
out.append(('(c) epsd2: M 20000 steps after reversal vs cap - k_r w dt 20000',0.1*Fn*R-kr*w*dt*20000,g(70000)[4]))
out.append(('(c) epsd2: M after reversal, on the cap (step 110000)',-0.1*Fn*R,g(110000)[4]))
rr=rows('roll_c_tors.dat'); out.append(('(c) epsd2: spin about the normal, torsionTorque off: |M| max',0.0,max(abs(y[3])+abs(y[4]) for y in rr)))
rr=rows('roll_c_torson.dat'); out.append(('(c) epsd2: spin about the normal, torsionTorque on: M at step 20000',kr*w*dt*20000,[y for y in rr if int(y[0])==20000][-1][3]))
rr=rows('roll_c_cdt.dat'); out.append(('(c) cdt: M (any step > 0) vs mu_r k_n delta R',0.1*kn*d0*R,[y for y in rr if int(y[0])==100][-1][4]))
rr=rows('roll_c_cdt_tilt.dat'); out.append(('(c) cdt: spin axis (0.6,0,0.8): M_z vs 0.8 mu_r k_n delta R (normal part removed after normalising)',0.8*0.1*kn*d0*R,[y for y in rr if int(y[0])==100][-1][4]))
for lab,p,m in out:
    rel = '' if (p!=p) else ('%.1e'%rd(m,p) if p!=0 else ('exact' if m==0 else 'abs %.1e'%m))
    if p!=p: rel='%.1e'%m
    print('| %s | %s | %s | %s |'%(lab, ('%.10e'%p) if p==p else '—', '%.10e'%m, rel))
