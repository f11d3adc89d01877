#!/usr/bin/env python3
"""Surface asperities of grain files (issue 29, item 1): how far the outermost micrograins stick out of
the D sphere, and the travel a rigid, non-rotating grain needs from first contact until 3 / 5
micrograins touch each platen (400 random loading directions, seed 2).

    python3 scripts/grain_asperities.py cases/grains/grain_4mm_normal.txt ...
"""
import math,random,sys,statistics as st
def load(f):
    B=[]
    for line in open(f):
        if line.startswith('ball'):
            _,x,y,z,r=line.split(); B.append((float(x)*1e3,float(y)*1e3,float(z)*1e3,float(r)*1e3))
    return B
for f in sys.argv[1:]:
    random.seed(2)
    B=load(f); D=float([l for l in open(f) if 'diameter_m' in l and 'core' not in l][0].split('=')[1])*1e3
    ext=max(math.sqrt(x*x+y*y+z*z)+r for x,y,z,r in B)
    prot=[];g3=[];g5=[];H=[]
    for _ in range(400):
        v=[random.gauss(0,1) for _ in range(3)]; n=math.sqrt(sum(a*a for a in v)); v=[a/n for a in v]
        up=sorted((x*v[0]+y*v[1]+z*v[2]+r for x,y,z,r in B),reverse=True)
        dn=sorted((-(x*v[0]+y*v[1]+z*v[2])+r for x,y,z,r in B),reverse=True)
        prot.append(up[0]-D/2); g3.append((up[0]-up[2])+(dn[0]-dn[2])); g5.append((up[0]-up[4])+(dn[0]-dn[4])); H.append(up[0]+dn[0])
    print(f.split('/')[-1], 'D',D,'extent radius-R %.3f mm'%(ext-D/2), 'top asperity above R: mean %.3f'%st.mean(prot),
          'height/D mean %.3f'%(st.mean(H)/D), 'rigid travel to 3 balls per platen (both) mean %.3f mm = %.2f%% D'%(st.mean(g3),100*st.mean(g3)/D),
          'to 5: %.3f mm = %.2f%% D'%(st.mean(g5),100*st.mean(g5)/D))
