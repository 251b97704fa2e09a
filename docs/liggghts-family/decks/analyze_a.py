import math,sys
E,nu,r=54e9,0.17,0.6e-6
Es=1/(2*(1-nu**2)/E); R=r*r/(2*r)
k=float(sys.argv[1]) if len(sys.argv)>1 else 2.864e8
fn=sys.argv[2] if len(sys.argv)>2 else 'pulloff_a.dat'
model=sys.argv[3] if len(sys.argv)>3 else 'sjkr'
def F(d):
    if d<=0: return 0.0
    dist=2*r-d
    if model=='sjkr':
        A=-math.pi/4*((dist-2*r)*(dist)*(dist)*(dist+2*r))/dist**2   # ri=rj
    else:
        A=math.pi*2*(2*r*r/(2*r))*d
    return 4/3*Es*math.sqrt(R)*d**1.5 - k*A
rows=[tuple(map(float,l.split())) for l in open(fn) if not l.startswith('#')]
maxrel=0;fmin=(1e9,0)
for s,d,f in rows:
    p=F(d)
    if abs(p)>1e-12: maxrel=max(maxrel,abs(f-p)/abs(p))
    if f<fmin[0]: fmin=(f,d)
    if d<0 and f!=0: print('nonzero force beyond contact',s,d,f)
# predicted minimum (fine scan)
best=min((F(i*1e-14),i*1e-14) for i in range(1,200000))
B=2*math.pi*R*k; A=4/3*Es*math.sqrt(R)
print('E*',Es,'R',R)
print('max rel diff point-by-point',maxrel)
print('measured max tension',-fmin[0],'at delta',fmin[1])
print('predicted (exact formula, scan) max tension',-best[0],'at',best[1])
print('closed form 4B^3/(27A^2) (drop delta^2 term)',4*B**3/(27*A**2),'at',(2*B/(3*A))**2)
print('3 pi gamma R (gamma=0.02)',3*math.pi*0.02*R)
print('rows beyond contact:',sum(1 for s,d,f in rows if d<0),'all zero:',all(f==0 for s,d,f in rows if d<0))
