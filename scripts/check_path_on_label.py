#!/usr/bin/env python3
# Checks that the ironing path of `ironkit perceive` lies on a labelled wrinkle, per scan of a
# bundled dataset: a scan passes when >= 80 % of its path points are within 1 cm of a labelled
# vertex. Usage: scripts/check_path_on_label.py DATASET DETECTOR [perceive flags...]
# (IRONKIT=path/to/ironkit; default build/src/cli/ironkit). Pure-python PLY reading: slow but small.
import struct
def read_ply(path):
    f=open(path,'rb'); props=[]; n=0
    while True:
        l=f.readline().decode().strip()
        if l.startswith('element vertex'): n=int(l.split()[2])
        if l.startswith('property'): props.append((l.split()[1], l.split()[2]))
        if l=='end_header': break
    fmt='<'+''.join({'float':'f','uchar':'B','int':'i','double':'d','uint':'I'}[t] for t,_ in props)
    sz=struct.calcsize(fmt); data=f.read(n*sz)
    names=[p for _,p in props]
    rows=[dict(zip(names, struct.unpack_from(fmt,data,i*sz))) for i in range(n)]
    return rows
import sys, json, subprocess
import os
B=os.environ.get('IRONKIT', 'build/src/cli/ironkit')
ds=sys.argv[1]; det=sys.argv[2]; extra=sys.argv[3:]
meta=json.load(open(ds+'/dataset.json'))
up=','.join(str(x) for x in meta['up_axis'])
ok=0; n=0
for s in meta['scans']:
    f=ds+'/'+s['file']
    subprocess.run([B,'perceive',f,'-o','/tmp/ironkit_path_check','--up',up,'--detector',det,'-q']+extra,check=True)
    r=json.load(open('/tmp/ironkit_path_check/result.json'))
    rows=read_ply(f)
    lab=[(v['x'],v['y'],v['z']) for v in rows if v['label']]
    path=r['path_scan']
    if not path or not lab:
        print(s['file'], 'status', r['status'], 'path', len(path), 'labelled', len(lab)); n+= 1 if lab else 0; continue
    near=0
    for p in path:
        d=min((p[0]-q[0])**2+(p[1]-q[1])**2+(p[2]-q[2])**2 for q in lab)
        if d <= 0.01**2: near+=1
    frac=near/len(path); n+=1; ok+= frac>=0.8
    print(s['file'], 'path', len(path), 'on-label fraction %.2f'%frac)
print('scans whose path lies on a labelled wrinkle (>=80%% of path points within 1 cm of a labelled vertex): %d / %d'%(ok,n))
