# the survey grid (boustrophedon) a ground-station tool draws, judged by the same sensing
method: lawnmower
