# step-by-step replica of LIGGGHTS 3.8 hertz + tangential history (+ optional sjkr) for the prescribed-motion deck
import math,sys
E,nu,r=54e9,0.17,0.6e-6
Es=1/(2*(1-nu**2)/E); G=E/(2*(1+nu)); Gs=1/(2*(2-nu)/G); R=r/2
args=dict(a.split('=') for a in sys.argv[1:])
fn=args.get('file','slide_b.dat'); mu=float(args.get('mu',0.5)); d0=float(args.get('d0',1e-9))
vs=float(args.get('vs',0.01)); dt=float(args.get('dt',1e-12)); nf=int(args.get('nfwd',60000)); nb=int(args.get('nback',80000))
k=float(args.get('ced',0)); tred=args.get('tred','off')=='on'
x2=2*r-d0
xi=[0.0,0.0,0.0]; y2=0.0
pred={}
def forces(y2,update,v2y):
    global xi
    dx,dy,dz=0-x2,0-y2,0.0
    d=math.sqrt(dx*dx+dy*dy); en=[dx/d,dy/d,0.0]; delta=2*r-d
    sq=math.sqrt(R*delta)
    kt=8*Gs*sq; Fn=4/3*Es*sq*delta
    A=math.pi*(r*r-d*d/4); Fcoh=-k*A
    Fcap=Fn+(Fcoh if tred else 0.0)
    vr=[0-0,0-v2y,0]; vn=sum(vr[i]*en[i] for i in range(3)); vt=[vr[i]-vn*en[i] for i in range(3)]
    if update:
        xi=[xi[i]+vt[i]*dt for i in range(3)]
        p=sum(xi[i]*en[i] for i in range(3)); xi=[xi[i]-p*en[i] for i in range(3)]
    s=math.sqrt(sum(c*c for c in xi)); Ft=[-kt*c for c in xi]
    if kt*s>mu*abs(Fcap) and s!=0:
        ratio=mu*abs(Fcap)/(kt*s); Ft=[c*ratio for c in Ft]
        if update: xi=[-c/kt for c in Ft]
    cri=r-0.5*delta
    tor=[en[1]*Ft[2]-en[2]*Ft[1], en[2]*Ft[0]-en[0]*Ft[2], en[0]*Ft[1]-en[1]*Ft[0]]
    f1=[(Fn+Fcoh)*en[i]+Ft[i] for i in range(3)]
    return f1,[-cri*c for c in tor],kt,Fn,Fcap
step=0
pred[0]=forces(0.0,False,vs)
for n in range(1,nf+1):
    y2=vs*dt*n; pred[n]=forces(y2,True,vs)
y0=y2
pred[nf]=forces(y0,False,-vs)  # setup of the second run: no history update
for n in range(1,nb+1):
    y2=y0-vs*dt*n; pred[nf+n]=forces(y2,True,-vs)
rows=[list(map(float,l.split())) for l in open(fn) if not l.startswith('#')]
mx=0; mxt=0; fmax=0
for row in rows:
    s=int(row[0]); f1,t1,kt,Fn,Fcap=pred[s]
    if abs(f1[1])>1e-10: mx=max(mx,abs(row[4]-f1[1])/abs(f1[1]))
    if abs(t1[2])>1e-18: mxt=max(mxt,abs(row[5]-t1[2])/abs(t1[2]))
    fmax=max(fmax,abs(row[4]))
f1,t1,kt,Fn,Fcap=pred[0]
print('kt(delta0)=%.8e N/m  Fn_hertz=%.8e N  mu|Fcap|=%.8e N  xi_cap=%.6e m'%(kt,Fn,mu*abs(Fcap),mu*abs(Fcap)/kt))
s=20000; print('step %d: measured fy1=%.10e  replica=%.10e  simple kt*v*t=%.10e'%(s,[r_ for r_ in rows if int(r_[0])==s][0][4],pred[s][0][1],kt*vs*dt*s))
print('max |fy1| measured %.10e ; replica plateau %.10e'%(fmax,max(abs(p[0][1]) for p in pred.values())))
print('max rel diff fy1 (replica vs measured)',mx,' torque tz1',mxt)
for s in (nf, nf+20000, nf+nb):
    m=[r_ for r_ in rows if int(r_[0])==s]
    if m: print('step',s,'measured fy1 %.10e replica %.10e tz1 %.6e replica %.6e tz2 %.6e'%(m[-1][4],pred[s][0][1],m[-1][5],pred[s][1][2],m[-1][6]))
