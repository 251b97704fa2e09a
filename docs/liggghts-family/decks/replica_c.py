# replica of LIGGGHTS 3.8 rolling_friction epsd2 / cdt (hertz normal) for in.roll_epsd2
import math,sys
E,nu,r=54e9,0.17,0.6e-6
Es=1/(2*(1-nu**2)/E); G=E/(2*(1+nu)); Gs=1/(2*(2-nu)/G); R=r/2
args=dict(a.split('=') for a in sys.argv[1:])
fn=args.get('file','roll_c.dat'); mur=float(args.get('mur',0.1)); d0=float(args.get('d0',1e-9))
w=float(args.get('w',1e4)); dt=float(args.get('dt',1e-12)); nf=int(args.get('nfwd',50000)); nb=int(args.get('nback',60000))
model=args.get('model','epsd2'); axis=[float(c) for c in args.get('axis','0,0,1').split(',')]; tors=args.get('tors','off')=='on'
en=[-1.0,0.0,0.0]
sq=math.sqrt(R*d0); kt=8*Gs*sq; kn=4/3*Es*sq; Fn=kn*d0; kr=kt*R*R
Mmax=abs(Fn)*R*mur
hist=[0.0,0.0,0.0]
def step(wrel,update):
    global hist
    if model=='epsd2':
        if not tors:
            p=sum(wrel[i]*en[i] for i in range(3)); wt=[wrel[i]-p*en[i] for i in range(3)]
        else: wt=wrel
        M=[hist[i]+kr*dt*wt[i] for i in range(3)]
        m=math.sqrt(sum(c*c for c in M))
        if m>Mmax: M=[c*Mmax/m for c in M]
        if update: hist=M[:]
    else:
        m=math.sqrt(sum(c*c for c in wrel))
        M=[mur*kn*d0*R*c/m for c in wrel] if m>0 else [0,0,0]
        if not tors:
            p=sum(M[i]*en[i] for i in range(3)); M=[M[i]-p*en[i] for i in range(3)]
    return [-c for c in M]   # torque on atom 1
pred={0:[0,0,0]}
for n in range(1,nf+1): pred[n]=step([-w*a for a in axis],True)
for n in range(1,nb+1): pred[nf+n]=step([w*a for a in axis],True)
rows=[list(map(float,l.split())) for l in open(fn) if not l.startswith('#')]
mx=0
for row in rows:
    s=int(row[0]); p=pred[s]
    for meas,pp in ((row[3],p[0]),(row[4],p[2])):
        if abs(pp)>1e-25: mx=max(mx,abs(meas-pp)/abs(pp))
        elif abs(meas)>1e-25: mx=max(mx,float('inf'))
print('kr=kt R^2=%.8e N m/rad  cap mu_r|Fn|R=%.8e N m  (cdt torque mu_r kn delta R=%.8e)'%(kr,Mmax,mur*kn*d0*R))
print('max rel diff replica vs measured (tqx1,tqz1):',mx)
for s in (10000,nf,nf+20000,nf+nb):
    m=[r_ for r_ in rows if int(r_[0])==s][-1]
    print('step',s,'measured tq1=(%.10e, %.10e) replica=(%.10e, %.10e)  simple kr*w*t=%.10e'%(m[3],m[4],pred[s][0],pred[s][2],kr*w*dt*s))
print('max |tq1| measured %.10e'%max(math.hypot(r_[3],r_[4]) for r_ in rows))
