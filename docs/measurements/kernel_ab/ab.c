/* Two builds of gru_kernel.c (symbols renamed A_ and B_ by ab.sh) on the same inputs:
 * SnapNet's encoder shape, a 3-tap conv feeding a GRU of H units (F = H conv channels,
 * T = 50 samples, T' = 48 steps; H = 64 runs that shape at R-RNN's width), forward with
 * everything backward keeps, then backward from a random final-state gradient, over 448
 * sequences in calls of N. A and B alternate for ROUNDS rounds; min and median per
 * 448 sequences, B/A, and whether all weight gradients are bit-identical.
 *
 *   ab H N ROUNDS
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
typedef int (*fwd_t)(int,int,int,int,int,const float*,long,long,long,const float*,const float*,const float*,const float*,const float*,const float*,float*,float*,float*,float*,float*);
typedef int (*bwd_t)(int,int,int,int,int,const float*,const float*,const float*,const float*,const float*,const float*,const float*,const float*,const float*,long,long,long,const float*,const float*,float*,float*,float*,float*,float*,float*,float*,long,long,long);
int A_gru_forward(); int A_gru_backward(); int B_gru_forward(); int B_gru_backward();  /* cast below */
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+t.tv_nsec*1e-9;}
static float *rnd(size_t n,float s){float*p=malloc(n*4);for(size_t i=0;i<n;i++)p[i]=s*((rand()/(float)RAND_MAX)*2-1);return p;}
static int cmpd(const void*a,const void*b){double x=*(double*)a,y=*(double*)b;return x<y?-1:x>y;}
int main(int argc,char**argv){
  int H=argc>1?atoi(argv[1]):32, N=argc>2?atoi(argv[2]):28, ROUNDS=argc>3?atoi(argv[3]):60;
  int F=H, K=3, Tw=50, T=Tw-K+1, G=3*H, R=448/N;
  fwd_t fw[2]={(fwd_t)A_gru_forward,(fwd_t)B_gru_forward}; bwd_t bw[2]={(bwd_t)A_gru_backward,(bwd_t)B_gru_backward};
  float *x=rnd((size_t)N*Tw,1), *cwT=rnd(K*F,.5), *cb=rnd(F,.1), *wihT=rnd(F*G,.2), *bih=rnd(G,.1), *whT=rnd(H*G,.2), *bhh=rnd(G,.1);
  float *whh=rnd(G*H,.2), *wih=rnd(G*F,.2);
  float *hs[2],*rz[2],*nn[2],*ghn[2],*dwihT[2],*dwhhT[2],*dbih[2],*dbhh[2],*dcwT[2],*dcb[2];
  float *dl=rnd((size_t)N*H,1);
  for(int v=0;v<2;v++){hs[v]=malloc(4L*N*T*H); rz[v]=malloc(8L*N*T*H); nn[v]=malloc(4L*N*T*H); ghn[v]=malloc(4L*N*T*H);
    dwihT[v]=calloc(F*G,4); dwhhT[v]=calloc(H*G,4); dbih[v]=calloc(G,4); dbhh[v]=calloc(G,4); dcwT[v]=calloc(K*F,4); dcb[v]=calloc(F,4);}
  double *tf[2],*tb[2]; for(int v=0;v<2;v++){tf[v]=malloc(8*ROUNDS);tb[v]=malloc(8*ROUNDS);}
  for(int rep=0;rep<ROUNDS;rep++) for(int v=0;v<2;v++){
    double f=0,b=0;
    for(int r=0;r<R;r++){
      double t0=now();
      fw[v](N,T,H,F,K,x,Tw,1,0,cwT,cb,wihT,bih,whT,bhh,hs[v],NULL,rz[v],nn[v],ghn[v]);
      double t1=now();
      bw[v](N,T,H,F,K,NULL,dl,whh,wih,hs[v],rz[v],nn[v],ghn[v],x,Tw,1,0,cwT,cb,dwihT[v],dwhhT[v],dbih[v],dbhh[v],dcwT[v],dcb[v],NULL,0,0,0);
      f+=t1-t0; b+=now()-t1;
    }
    tf[v][rep]=f*1e3; tb[v][rep]=b*1e3;
  }
  double maxd=0; for(size_t i=0;i<(size_t)N*T*H;i++){double d=hs[0][i]-hs[1][i]; if(d<0)d=-d; if(d>maxd)maxd=d;}
  double maxg=0; for(int i=0;i<H*G;i++){double d=(dwhhT[0][i]-dwhhT[1][i])/(1e-3+ (dwhhT[0][i]<0?-dwhhT[0][i]:dwhhT[0][i])); if(d<0)d=-d; if(d>maxg)maxg=d;}
  int same=1; for(int i=0;i<F*G;i++) same&=dwihT[0][i]==dwihT[1][i];
  for(int i=0;i<H*G;i++) same&=dwhhT[0][i]==dwhhT[1][i];
  for(int i=0;i<K*F;i++) same&=dcwT[0][i]==dcwT[1][i];
  for(int i=0;i<F;i++) same&=dcb[0][i]==dcb[1][i];
  for(int i=0;i<G;i++) same&=dbih[0][i]==dbih[1][i]&&dbhh[0][i]==dbhh[1][i];
  printf("all gradients bit-identical: %s\n", same?"yes":"no");
  for(int v=0;v<2;v++){qsort(tf[v],ROUNDS,8,cmpd);qsort(tb[v],ROUNDS,8,cmpd);
    printf("%c H=%d N=%d: fwd min %.2f med %.2f | bwd min %.2f med %.2f ms per 448 seqs\n","AB"[v],H,N,tf[v][0],tf[v][ROUNDS/2],tb[v][0],tb[v][ROUNDS/2]);}
  printf("B/A med fwd %.3f bwd %.3f total %.3f; max |hs diff| %.2g, max rel dWhh diff %.2g\n", tf[1][ROUNDS/2]/tf[0][ROUNDS/2], tb[1][ROUNDS/2]/tb[0][ROUNDS/2], (tf[1][ROUNDS/2]+tb[1][ROUNDS/2])/(tf[0][ROUNDS/2]+tb[0][ROUNDS/2]), maxd, maxg);
}
