set terminal pngcairo size 1000,560 noenhanced font 'DejaVu Sans,10'
set output 'docs/campaign/main200/figures/3_1-speed_mean_mps.png'
set title '3.1: speed error, mean |v - v_sp| (m/s), 200 vehicles'
set style fill solid 0.3 border -1
set style boxplot outliers pointtype 7
set style data boxplot
set boxwidth 0.5
set pointsize 0.35
set grid ytics
set key off
set xtics rotate by -25
set logscale y
set xtics ('fixed' 1, 'fuzzy' 2, 'fixed-tuned' 3, 'fuzzy-tuned' 4)
set xrange [0.3:4.7]
plot for [i=1:4] 'docs/campaign/main200/figures/3_1-speed_mean_mps.dat' using (i):i
